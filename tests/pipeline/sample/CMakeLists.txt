# The measurement kernels (dem/measure/) and the time analysis (pipeline/sample/).
set(dir ${CMAKE_CURRENT_LIST_DIR})
chuteflow_add_test(sample_measure_kernel_test SOURCES ${dir}/measure_kernel_test.cpp
  LIBS chuteflow::dem)
chuteflow_add_test(sample_stress_test
  SOURCES ${dir}/contact_stress_test.cpp ${dir}/kinetic_stress_test.cpp
  LIBS chuteflow::sample)
chuteflow_add_test(sample_statistics_test
  SOURCES ${dir}/statistics_test.cpp ${dir}/spectrum_test.cpp ${dir}/steady_state_test.cpp
  LIBS chuteflow::sample)
chuteflow_add_test(sample_codec_test SOURCES ${dir}/profile_codec_test.cpp
  LIBS chuteflow::sample)
chuteflow_add_test(sample_analyze_test SOURCES ${dir}/analyze_test.cpp LIBS chuteflow::sample)
# A bed settled by the engine (minutes on two cores).
chuteflow_add_test(sample_settled_bed_test SOURCES ${dir}/settled_bed_test.cpp
  LIBS chuteflow::sample LABELS slow)
foreach(t sample_stress_test sample_statistics_test sample_codec_test sample_analyze_test)
  target_include_directories(${t} PRIVATE ${dir})
endforeach()
target_include_directories(sample_measure_kernel_test PRIVATE ${dir})
