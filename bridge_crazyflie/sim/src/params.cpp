#include "snnpilot/sim/params.hpp"

#include <filesystem>
#include <string>

#include "snnpilot/common/xml.hpp"

#ifndef SNNPILOT_SOURCE_DIR
#define SNNPILOT_SOURCE_DIR "."
#endif

namespace snnpilot::sim {

const ParamTable& sim_param_table() {
  return sim_param_binding().table();
}

SimParams sim_params_from(const ParamSet& s) {
  return sim_param_binding().read(s);
}

SimParams default_sim_params() {
  return sim_param_binding().resolve({}, "simulator");
}

RawParams read_sim_config(const std::string& path) {
  const auto doc = xml::load(path, "simulator");
  return xml::read_params(doc, doc.root());
}

SimParams load_sim_params(const std::vector<std::string>& files, const RawParams& overrides) {
  RawParams raw;
  for (const auto& f : files) {
    for (auto& [k, v] : read_sim_config(f)) raw[k] = v;
  }
  for (auto& [k, v] : overrides) raw[k] = v;
  return sim_params_from(resolve_params(sim_param_table(), raw, "simulator"));
}

std::vector<std::string> config_files(const std::vector<std::string>& extra) {
  std::vector<std::string> files;
  const std::string repo_config = std::string(SNNPILOT_SOURCE_DIR) + "/config/crazyflie_teensy.xml";
  if (std::filesystem::exists(repo_config)) files.push_back(repo_config);
  for (const auto& f : extra)
    if (!f.empty()) files.push_back(f);
  return files;
}

}  // namespace snnpilot::sim
