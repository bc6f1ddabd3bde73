# chuteflow::dem — the DEM engine: particles, contact laws, neighbour search, integration,
# the settle and flow drivers, per-snapshot measurement kernels (measure/) and the state's
# exchange formats as text (io/: LAMMPS data, dump, VTK). No file or catalog I/O.
add_library(chuteflow_dem STATIC
  base.cpp
  contact/hertz_mindlin.cpp
  contact/restitution.cpp
  drivers/flow.cpp
  drivers/settle.cpp
  force_kernel.cpp
  io/lammps_data.cpp
  io/state_files.cpp
  measure/bin_spec.cpp
  measure/profile_kernel.cpp
  measure/sphere_slab.cpp
  neighbor_list.cpp
  presets.cpp
  row_balance.cpp
  scene.cpp
  serialization.cpp
  simulation.cpp
  stability.cpp
  state.cpp
  time_step.cpp
  version.cpp
)
add_library(chuteflow::dem ALIAS chuteflow_dem)
target_link_libraries(chuteflow_dem
  PUBLIC chuteflow::options chuteflow::core Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE OpenMP::OpenMP_CXX)
# sqrt without the errno check (its result is correctly rounded either way): no effect on the
# numbers, fewer branches in the force kernel. No -march: results stay the same on any x86-64.
target_compile_options(chuteflow_dem PRIVATE -fno-math-errno)
# The batched contact law is a loop of selects; GCC vectorizes it only when a comparison may not
# trap (FP exceptions are never unmasked here). Its AVX-512 clone would have FMA, which GCC
# contracts a * b + c into by default: -ffp-contract=off keeps every clone to the same correctly
# rounded operations, so all give the scalar law's bits (tests/dem/batch_law_test.cpp).
set_source_files_properties(force_kernel.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-trapping-math;-ffp-contract=off")
