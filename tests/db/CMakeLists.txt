# Catalog tests: real SQLite files in temporary directories, real child processes.
chuteflow_add_test(db_hashing_test
  SOURCES sha256_test.cpp canonical_json_test.cpp
  LIBS chuteflow::db)
chuteflow_add_test(db_catalog_test
  SOURCES catalog_roundtrip_test.cpp catalog_integrity_test.cpp catalog_import_test.cpp
    catalog_fault_test.cpp query_test.cpp
  LIBS chuteflow::db SQLite::SQLite3)

# The child process that catalog_process_test starts, kills and runs concurrently.
add_executable(catalog_writer_helper catalog_writer_helper.cpp)
target_link_libraries(catalog_writer_helper PRIVATE chuteflow::db SQLite::SQLite3 chuteflow::options)
chuteflow_add_test(db_process_test
  SOURCES catalog_process_test.cpp
  LIBS chuteflow::db SQLite::SQLite3)
add_dependencies(db_process_test catalog_writer_helper)
target_compile_definitions(db_process_test PRIVATE
  CHUTEFLOW_DB_HELPER="$<TARGET_FILE:catalog_writer_helper>")

# A catalog shaped as a workflow leaves it (example_catalog_writer.cpp), written once per test run;
# every example query of docs/catalog.md must return rows on it, and the Python reader
# (python/chuteflow_catalog.py) reads it.
add_executable(example_catalog_writer example_catalog_writer.cpp)
target_link_libraries(example_catalog_writer PRIVATE chuteflow::db chuteflow::options)
set(example_catalog ${CMAKE_CURRENT_BINARY_DIR}/example/chuteflow.db)
add_test(NAME example_catalog_setup
  COMMAND sh -c "rm -rf \"$1\" && mkdir -p \"$1\" && \"$2\" \"$1/chuteflow.db\"" sh
    ${CMAKE_CURRENT_BINARY_DIR}/example $<TARGET_FILE:example_catalog_writer>)
set_tests_properties(example_catalog_setup PROPERTIES FIXTURES_SETUP example_catalog)
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME docs_catalog_examples_test
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/catalog_examples_test.py
      --doc ${PROJECT_SOURCE_DIR}/docs/catalog.md --catalog ${example_catalog}
      --chuteflow $<TARGET_FILE:chuteflow>)
  add_test(NAME python_reader_test
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/reader_test.py ${example_catalog})
  set_tests_properties(docs_catalog_examples_test python_reader_test PROPERTIES
    FIXTURES_REQUIRED example_catalog
    ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python")
else()
  # A visible failure rather than silently missing tests: scripts/deps.sh installs python3.
  message(WARNING "python3 not found: the docs' queries and the Python reader are not tested")
  add_test(NAME python_tests_need_python3 COMMAND ${CMAKE_COMMAND} -E false)
endif()
