# chuteflow::core — what every library shares and nothing else: the error ladder (errors.h) and
# the one config reader (config_reader.h). It depends on no other chuteflow library, so dem, db,
# fit and pipeline can all link it without a cycle.
add_library(chuteflow_core STATIC
  config_reader.cpp
)
add_library(chuteflow::core ALIAS chuteflow_core)
target_link_libraries(chuteflow_core
  PUBLIC chuteflow::options nlohmann_json::nlohmann_json)
