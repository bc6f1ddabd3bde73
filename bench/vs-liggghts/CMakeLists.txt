# bench/vs-liggghts: chuteflow against LIGGGHTS 3.8 and LAMMPS on the paper's chute scene.
# run.sh drives the comparison; this target is chuteflow's half of it. It needs the engine's
# settle driver, simulation and serialization in chuteflow::dem, so it is added only once
# dem/CMakeLists.txt lists them (the engine is written in parallel with this benchmark).
get_target_property(chuteflow_dem_sources chuteflow_dem SOURCES)
if("drivers/settle.cpp" IN_LIST chuteflow_dem_sources AND
   "simulation.cpp" IN_LIST chuteflow_dem_sources AND
   "serialization.cpp" IN_LIST chuteflow_dem_sources)
  add_executable(chuteflow_flow_bench chuteflow_flow_bench.cpp)
  target_link_libraries(chuteflow_flow_bench PRIVATE chuteflow::dem chuteflow::options CLI11::CLI11)
  # Two-body trajectories beside LIGGGHTS' (two_body.py).
  add_executable(chuteflow_two_body two_body.cpp)
  target_link_libraries(chuteflow_two_body PRIVATE chuteflow::dem CLI11::CLI11)
else()
  message(STATUS "bench/vs-liggghts: chuteflow::dem has no settle/simulation/serialization yet; "
                 "chuteflow_flow_bench not built (run.sh then times LIGGGHTS and LAMMPS only)")
endif()
