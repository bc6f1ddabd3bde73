# libFuzzer targets (clang only; -DCHUTEFLOW_FUZZ=ON). Every source is compiled with
# -fsanitize=fuzzer-no-link,address,undefined (top-level CMakeLists.txt), each target links
# libFuzzer's main. docs/testing.md gives the commands and the last results.
#
# The decoders are built from their own sources, not from chuteflow::dem: the engine's force
# kernel uses GCC-only function multiversioning that clang refuses, and no decoder needs it.
set(dem ${PROJECT_SOURCE_DIR}/dem)
add_library(chuteflow_fuzz_decoders STATIC
  ${dem}/base.cpp ${dem}/presets.cpp ${dem}/scene.cpp ${dem}/serialization.cpp ${dem}/state.cpp
  ${dem}/time_step.cpp ${dem}/version.cpp ${dem}/contact/hertz_mindlin.cpp
  ${dem}/contact/restitution.cpp
  ${PROJECT_SOURCE_DIR}/pipeline/sample/profile_codec.cpp
  ${PROJECT_SOURCE_DIR}/pipeline/stages/flow_checkpoint.cpp
  ${PROJECT_SOURCE_DIR}/core/config_reader.cpp)
find_package(ZLIB REQUIRED)
target_link_libraries(chuteflow_fuzz_decoders
  PUBLIC chuteflow::options Eigen3::Eigen nlohmann_json::nlohmann_json ZLIB::ZLIB)

function(chuteflow_add_fuzzer name)
  cmake_parse_arguments(FUZZ "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${FUZZ_SOURCES})
  target_link_libraries(${name} PRIVATE chuteflow::options ${FUZZ_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

chuteflow_add_fuzzer(fuzz_checkpoint SOURCES fuzz_checkpoint.cpp LIBS chuteflow_fuzz_decoders)
chuteflow_add_fuzzer(fuzz_artifact SOURCES fuzz_artifact.cpp LIBS chuteflow_fuzz_decoders)
chuteflow_add_fuzzer(fuzz_json_document SOURCES fuzz_json_document.cpp
  LIBS chuteflow_fuzz_decoders)
