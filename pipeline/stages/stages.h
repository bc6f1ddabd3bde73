// The functions the registry's rows name (pipeline/stage_registry.cpp), grouped by stage; each
// group is defined in its stage's file (settle_stage.cpp, ...) and its config parser in
// stage_configs.cpp. A stage's options add its own command-line flags; its request function
// turns them, and the upstream executions they name, into a request.
#pragma once

#include "pipeline/stage_registry.h"
#include "pipeline/stages/stage_runner.h"

namespace chuteflow::pipeline {

void settle_options(CLI::App& app, StageFlags& flags);
void settle_request(const StageDeclaration& self, const StageFlags& flags,
                    const CatalogStack& catalogs, StageRequest& request);
db::StageOutputs settle_stage(const StageWork& work);

void flow_options(CLI::App& app, StageFlags& flags);
void flow_request(const StageDeclaration& self, const StageFlags& flags,
                  const CatalogStack& catalogs, StageRequest& request);
db::StageOutputs flow_stage(const StageWork& work);

void sample_options(CLI::App& app, StageFlags& flags);
void sample_request(const StageDeclaration& self, const StageFlags& flags,
                    const CatalogStack& catalogs, StageRequest& request);
db::StageOutputs sample_stage(const StageWork& work);

void fit_options(CLI::App& app, StageFlags& flags);
void fit_request(const StageDeclaration& self, const StageFlags& flags,
                 const CatalogStack& catalogs, StageRequest& request);
void check_fit_inputs(const StageRequest& request, const Resolution& resolution);
db::StageOutputs fit_stage(const StageWork& work);

void predict_options(CLI::App& app, StageFlags& flags);
void predict_request(const StageDeclaration& self, const StageFlags& flags,
                     const CatalogStack& catalogs, StageRequest& request);
db::StageOutputs predict_stage(const StageWork& work);

}  // namespace chuteflow::pipeline
