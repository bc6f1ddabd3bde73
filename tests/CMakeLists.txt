# GoogleTest suites, one folder per library. Tests labelled `slow` (long physics checks) and
# `slurm` (needs a local SLURM) are excluded from the default run; see docs/testing.md.

# chuteflow_add_test(NAME SOURCES src... LIBS lib... [LABELS label...])
function(chuteflow_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main GTest::gmock chuteflow::options)
  set(props "")
  if(ARG_LABELS)
    set(props PROPERTIES LABELS "${ARG_LABELS}")
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    DISCOVERY_TIMEOUT 60 ${props})
endfunction()

add_subdirectory(dem)
add_subdirectory(db)
add_subdirectory(fit)
add_subdirectory(pipeline)
