# DEM engine tests: configs, neighbour search, integrator invariants, determinism, checkpoints,
# settling. The contact-law tests live in contact/ (their own engineer).
chuteflow_add_test(dem_engine_test
  SOURCES
    scene_test.cpp
    neighbor_list_test.cpp
    integrator_test.cpp
    determinism_test.cpp
    early_exit_test.cpp
    relative_motion_test.cpp
    row_balance_test.cpp
    step_barrier_test.cpp
    batch_law_test.cpp
    serialization_test.cpp
    settle_test.cpp
    stability_test.cpp
    list_validity_test.cpp
    adaptive_time_step_test.cpp
    base_test.cpp
  LIBS chuteflow::dem)

# LIGGGHTS' tangential rule (kLiggghts) term by term and a sliding-to-rolling trajectory.
chuteflow_add_test(dem_liggghts_law_test
  SOURCES liggghts_law_test.cpp
  LIBS chuteflow::dem)

# LAMMPS/LIGGGHTS data files: parser, errors, State export -> import.
chuteflow_add_test(dem_lammps_data_test
  SOURCES lammps_data_test.cpp
  LIBS chuteflow::dem)

# The full paper scene (8000 particles on a 20 d x 20 d base): minutes.
chuteflow_add_test(dem_engine_slow_test
  SOURCES settle_paper_test.cpp
  LIBS chuteflow::dem
  LABELS slow)

add_subdirectory(contact)
