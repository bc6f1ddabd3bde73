#include "pipeline/plan.h"

#include <algorithm>
#include <map>

namespace chuteflow::pipeline {

namespace {

class PlanBuilder {
 public:
  std::size_t add(StageRequest request, std::vector<std::size_t> deps) {
    const std::string identity = request.to_json().dump();
    auto it = index_.find(identity);
    if (it != index_.end()) return it->second;
    plan_.nodes.push_back({std::move(request), std::move(deps)});
    index_.emplace(identity, plan_.nodes.size() - 1);
    return plan_.nodes.size() - 1;
  }
  const StageRequest& request(std::size_t node) const { return plan_.nodes[node].request; }
  Plan take() { return std::move(plan_); }

 private:
  Plan plan_;
  std::map<std::string, std::size_t> index_;
};

}  // namespace

std::optional<std::size_t> Plan::find(const StageRequest& request) const {
  const std::string identity = request.to_json().dump();
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].request.to_json().dump() == identity) return i;
  }
  return std::nullopt;
}

Plan build_plan(const Workflow& workflow) {
  PlanBuilder builder;
  std::vector<std::size_t> samples;
  for (const Scene& scene : expand_scenes(workflow)) {
    std::optional<std::size_t> previous;
    for (StageKind stage : workflow.stages) {
      StageRequest request;
      request.stage = stage;
      switch (stage) {
        case StageKind::settle:
          request.label = scene.scene_label;
          request.config = scene.scene;
          break;
        case StageKind::flow:
          request.label = scene.flow_label;
          request.config = scene.flow;
          request.upstream() = {builder.request(*previous)};
          break;
        default:
          request.label = scene.label;
          request.config = scene.sample;
          request.upstream() = {builder.request(*previous)};
          break;
      }
      std::vector<std::size_t> deps;
      if (previous) deps.push_back(*previous);
      previous = builder.add(std::move(request), std::move(deps));
    }
    if (workflow.stages.size() == 3) samples.push_back(*previous);
  }
  // A scene listed twice (identical configs) yields one sample node.
  std::sort(samples.begin(), samples.end());
  samples.erase(std::unique(samples.begin(), samples.end()), samples.end());

  std::vector<StageRequest> runs;
  for (std::size_t node : samples) runs.push_back(builder.request(node));
  std::map<std::string, std::size_t> fit_nodes;  // "<fit name>/<model>" -> node
  for (const FitSpec& fit : workflow.fits) {
    for (const std::string& model : fit.models) {
      StageRequest request;
      request.stage = StageKind::fit;
      request.label = fit.name + "/" + model;
      request.config = {{"name", fit.name},
                        {"where", fit.where},
                        {"model", model},
                        {"method", fit.method},
                        {"options", fit.options}};
      request.upstream() = runs;
      const std::string label = request.label;
      fit_nodes[label] = builder.add(std::move(request), samples);
    }
  }
  std::vector<std::size_t> outcomes = samples;
  for (const auto& [name, node] : fit_nodes) outcomes.push_back(node);
  for (const PredictSpec& prediction : workflow.predictions) {
    for (double theta : prediction.theta_deg) {
      StageRequest request;
      request.stage = StageKind::predict;
      request.label = prediction.laws + " theta_deg=" + nlohmann::json(theta).dump();
      request.config = {
          {"laws", prediction.laws}, {"theta_deg", theta}, {"options", prediction.options}};
      std::vector<std::size_t> deps;
      if (auto it = fit_nodes.find(prediction.laws); it != fit_nodes.end()) {
        request.upstream() = {builder.request(it->second)};
        deps.push_back(it->second);
      }
      outcomes.push_back(builder.add(std::move(request), std::move(deps)));
    }
  }
  if (workflow.report.enabled) {
    StageRequest request;
    request.stage = StageKind::report;
    request.label = workflow.name;
    request.config = {{"workflow", workflow.name}, {"output", workflow.report.output}};
    for (std::size_t node : outcomes) {
      const StageRequest& input = builder.request(node);
      request.inputs[std::string(stage_name(input.stage))].push_back(input);
    }
    builder.add(std::move(request), outcomes);
  }
  return builder.take();
}

std::vector<std::size_t> dependents(const Plan& plan, std::size_t node) {
  std::vector<bool> marked(plan.nodes.size(), false);
  marked[node] = true;
  std::vector<std::size_t> result;
  for (std::size_t i = node + 1; i < plan.nodes.size(); ++i) {
    for (std::size_t dep : plan.nodes[i].deps) {
      if (marked[dep]) {
        marked[i] = true;
        result.push_back(i);
        break;
      }
    }
  }
  return result;
}

}  // namespace chuteflow::pipeline
