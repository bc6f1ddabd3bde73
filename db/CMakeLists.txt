# chuteflow::db — the catalog: one SQLite file plus a content-addressed artifact store.
add_library(chuteflow_db STATIC
  artifact_store.cpp
  canonical_json.cpp
  catalog.cpp
  errors.cpp
  executions.cpp
  import.cpp
  process.cpp
  query.cpp
  records.cpp
  results_read.cpp
  results_write.cpp
  schema.cpp
  sha256.cpp
  sqlite.cpp
)
add_library(chuteflow::db ALIAS chuteflow_db)
target_link_libraries(chuteflow_db
  PUBLIC chuteflow::options chuteflow::core nlohmann_json::nlohmann_json
  PRIVATE SQLite::SQLite3 OpenSSL::Crypto)
