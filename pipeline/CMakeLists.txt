# chuteflow::pipeline — the stages (settle, flow, sample, fit, predict, report), the workflow
# planner and its executors. Executables in apps/ are thin mains over this library.
add_library(chuteflow_pipeline STATIC
  catalog_stack.cpp
  cost_model.cpp
  executor.cpp
  exit_codes.cpp
  interrupt.cpp
  local_executor.cpp
  plan.cpp
  progress.cpp
  progress_board.cpp
  runner.cpp
  runner_cli.cpp
  runner_summary.cpp
  shard_merge.cpp
  slurm_executor.cpp
  cli_checks.cpp
  stage_cli.cpp
  resolve.cpp
  stage_registry.cpp
  stage_request.cpp
  state_export.cpp
  workflow.cpp
  stages/fit_stage.cpp
  stages/flow_checkpoint.cpp
  stages/flow_stage.cpp
  stages/predict_stage.cpp
  stages/report_stage.cpp
  stages/sample_stage.cpp
  stages/settle_stage.cpp
  stages/stage_configs.cpp
  stages/stage_runner.cpp
)
add_library(chuteflow::pipeline ALIAS chuteflow_pipeline)
target_link_libraries(chuteflow_pipeline
  PUBLIC chuteflow::options chuteflow::dem chuteflow::db chuteflow::fit chuteflow::sample
         chuteflow::report chuteflow::accuracy
         nlohmann_json::nlohmann_json
  PRIVATE Threads::Threads CLI11::CLI11)

add_subdirectory(sample)
add_subdirectory(accuracy)
add_subdirectory(report)
add_subdirectory(apps)
