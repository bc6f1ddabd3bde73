# chuteflow::report tests: figures from synthetic ReportData (checked by decoding the PNGs with
# libpng), the HTML page, VTK round trips, Pareto fronts and confidence bands.
set(report_test_dir ${CMAKE_CURRENT_LIST_DIR})
find_package(PNG)
if(PNG_FOUND)
  chuteflow_add_test(report_test
    SOURCES
      ${report_test_dir}/png_inspect.cpp
      ${report_test_dir}/report_test.cpp
      ${report_test_dir}/synthetic_report.cpp
    LIBS chuteflow::report PNG::PNG)
else()
  # A visible failure rather than a silently missing suite: scripts/deps.sh should install it.
  message(WARNING "libpng-dev not found: report_test cannot decode its figures")
  add_test(NAME report_test_needs_libpng COMMAND ${CMAKE_COMMAND} -E false)
endif()
chuteflow_add_test(report_unit_test
  SOURCES
    ${report_test_dir}/confidence_band_test.cpp
    ${report_test_dir}/html_page_test.cpp
    ${report_test_dir}/oscillation_figure_test.cpp
    ${report_test_dir}/pareto_test.cpp
    ${report_test_dir}/plot_test.cpp
    ${report_test_dir}/vtk_writer_test.cpp
  LIBS chuteflow::report nlohmann_json::nlohmann_json)
chuteflow_add_test(report_catalog_test
  SOURCES ${report_test_dir}/catalog_loader_test.cpp
  LIBS chuteflow::report chuteflow::db chuteflow::fit)
# The report stage's key (the accuracy points file's hash) and `chuteflow report` itself (a few
# seconds: two reports of an empty catalog are drawn).
chuteflow_add_test(report_stage_test
  SOURCES ${report_test_dir}/report_stage_test.cpp
  LIBS chuteflow::pipeline chuteflow::db)
target_compile_definitions(report_stage_test PRIVATE
  CHUTEFLOW_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(report_stage_test chuteflow)
