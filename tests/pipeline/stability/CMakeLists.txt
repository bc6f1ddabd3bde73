# Where the methods fail, driven on purpose through the engine and the time analysis: too large a
# dt, a steep (accelerating) chute, very soft grains, a NaN in a state; the flow that stops at a
# target error; the numerics chooser. About 30 s in Release on small beds (docs/stability.md).
chuteflow_add_test(pipeline_stability_test
  SOURCES stability_test.cpp convergence_test.cpp numerics_test.cpp
  LIBS chuteflow::accuracy)
# The flow stage's options (VTK snapshots, target_error_I) and its soft-grain message, on a real
# catalog file (a 180-particle bed, 20 t0 flows: seconds).
chuteflow_add_test(pipeline_flow_stage_test
  SOURCES flow_stage_test.cpp
  LIBS chuteflow::pipeline chuteflow::db)
