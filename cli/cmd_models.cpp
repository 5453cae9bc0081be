// sphc models: every registered model with its parameters and domains.
#include <iostream>

#include "cli/common.h"
#include "model/registry.h"

namespace sphc::cli {
namespace {

struct ModelsCommandOptions {
  bool json = false;
};

int run_models(const ModelsCommandOptions& o) {
  nlohmann::json list = nlohmann::json::array();
  for (const ModelFamily& f : Registry::instance().families()) {
    nlohmann::json j;
    j["name"] = f.name;
    j["kind_id"] = static_cast<int>(f.kind);
    j["summary"] = f.summary;
    j["survey_section"] = f.section;
    j["quantized"] = f.quantized;  // has a --precision q form
    nlohmann::json domains = nlohmann::json::array();
    for (Domain d : f.domains) domains.push_back(std::string(to_string(d)));
    j["domains"] = domains;
    nlohmann::json params = nlohmann::json::array();
    for (const ParamInfo& p : f.params) {
      params.push_back({{"key", p.key}, {"help", p.help}, {"default", p.default_value}, {"choices", p.choices}});
    }
    j["parameters"] = params;
    list.push_back(j);
  }
  if (o.json) {
    print_json(list, false);
    return kExitOk;
  }
  for (const auto& j : list) {
    std::string domains;
    for (const auto& d : j["domains"]) domains += (domains.empty() ? "" : ",") + d.get<std::string>();
    std::cout << j["name"].get<std::string>() << "  (survey " << j["survey_section"].get<std::string>() << "; "
              << domains << ")\n    " << j["summary"].get<std::string>() << "\n";
    for (const auto& p : j["parameters"]) {
      std::string choices;
      for (const auto& c : p["choices"]) choices += (choices.empty() ? "" : "|") + c.get<std::string>();
      std::cout << "    " << p["key"].get<std::string>() << "=" << (choices.empty() ? "N" : choices);
      if (!p["default"].get<std::string>().empty()) std::cout << " (default " << p["default"].get<std::string>() << ")";
      std::cout << "  " << p["help"].get<std::string>() << "\n";
    }
  }
  return kExitOk;
}

}  // namespace

Command add_models_command(CLI::App& app, const GlobalOptions&) {
  auto o = std::make_shared<ModelsCommandOptions>();
  CLI::App* sub = app.add_subcommand("models", "list every model with its parameters and domains");
  sub->add_flag("--json", o->json, "JSON on stdout");
  return {sub, [o] { return run_models(*o); }};
}

}  // namespace sphc::cli
