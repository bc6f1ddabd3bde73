# The pipeline's tests: workflow schema, planner (real catalog, fake stages), executors,
# progress; the stage executables end to end on a tiny workflow. The sample and report
# engineers' suites live in sample/ and report/.
chuteflow_add_test(pipeline_workflow_test SOURCES workflow_test.cpp LIBS chuteflow::pipeline)
chuteflow_add_test(pipeline_progress_test SOURCES progress_test.cpp LIBS chuteflow::pipeline)
chuteflow_add_test(pipeline_local_executor_test SOURCES local_executor_test.cpp
  LIBS chuteflow::pipeline)
chuteflow_add_test(pipeline_planner_test SOURCES planner_test.cpp LIBS chuteflow::pipeline)
# The dry run's cost estimate.
chuteflow_add_test(pipeline_cost_model_test SOURCES cost_model_test.cpp LIBS chuteflow::pipeline)
# chuteflow export: a catalog's state as data file, dump and VTK.
chuteflow_add_test(pipeline_state_export_test SOURCES state_export_test.cpp
  LIBS chuteflow::pipeline)
# The quickstart's stage keys, pinned (a refactor must not make catalogued runs stale).
chuteflow_add_test(pipeline_stage_keys_test SOURCES stage_keys_test.cpp LIBS chuteflow::pipeline)
target_compile_definitions(pipeline_stage_keys_test PRIVATE
  CHUTEFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_subdirectory(sample)
add_subdirectory(report)

# The SLURM executor's planning and the shard merge (no cluster needed).
chuteflow_add_test(pipeline_slurm_executor_test SOURCES slurm/slurm_executor_test.cpp
  LIBS chuteflow::pipeline)
# A real single-host SLURM (slurmctld + slurmd + munge, configured by the script in a temporary
# folder); needs root to start them, so it is labelled and left out of the default run
# (scripts/test.sh runs it after the default suite). Exit 77: SLURM cannot run here (skipped).
add_test(NAME pipeline_slurm_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set_tests_properties(pipeline_slurm_test PROPERTIES LABELS slurm TIMEOUT 600 SKIP_RETURN_CODE 77)

# The stage executables end to end (seconds: 200 particles, 20 t0 of flow).
chuteflow_add_test(pipeline_end_to_end_test SOURCES end_to_end_test.cpp
  LIBS chuteflow::db chuteflow::dem)
target_compile_definitions(pipeline_end_to_end_test PRIVATE
  CHUTEFLOW_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(pipeline_end_to_end_test chuteflow settle flow sample fit predict)

add_subdirectory(stability)

# docs/workflow-fields.md is generated from the code that validates the keys: the test fails when
# it is stale (regenerate: build/bin/workflow_fields > docs/workflow-fields.md).
add_executable(workflow_fields workflow_fields.cpp)
target_link_libraries(workflow_fields PRIVATE chuteflow::pipeline chuteflow::options)
add_test(NAME docs_workflow_fields_test
  COMMAND workflow_fields --check ${PROJECT_SOURCE_DIR}/docs/workflow-fields.md)

# The corpus of bad inputs against the real executables (tests/pipeline/corpus_test.cpp): one
# process per case; labelled `slow-corpus`: `ctest -L corpus` runs it, the default run (which excludes `slow`) does not.
chuteflow_add_test(pipeline_corpus_test SOURCES corpus_test.cpp LIBS chuteflow::db
  LABELS slow-corpus)
target_compile_definitions(pipeline_corpus_test PRIVATE
  CHUTEFLOW_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(pipeline_corpus_test chuteflow settle flow sample fit predict)

# The docs are references: no machine's temporary paths in them (a catalog's own store/tmp/ is a
# folder of the product), and docs/performance.md holds the current figures in at most 300 lines.
add_test(NAME docs_reference_test
  COMMAND sh -c "! grep -rn '/tmp/' docs README.md | grep -v 'store/tmp/' && test $(wc -l < docs/performance.md) -le 300"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
