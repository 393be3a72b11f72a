// snnpilot run PIPELINE.xml | snnpilot component TYPE --param k=v … | snnpilot components
#include <iostream>
#include <optional>

#include "cli.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/framework/container.hpp"
#include "snnpilot/framework/registry.hpp"

namespace snnpilot::cli {
namespace {

using framework::Container;

struct RunOptions {
  std::string pipeline;
  std::vector<std::string> sets;  // COMPONENT.PARAM=VALUE
  std::string dds;
  std::string vehicle;
  int domain = -1;
  double seconds = 0;
};

struct ComponentOptions {
  std::string type;
  std::string name;
  std::vector<std::string> params;
  std::vector<std::string> remaps;
  RunOptions run;
  bool describe = false;
};

void add_common_options(CLI::App* cmd, RunOptions& o) {
  cmd->add_option("--dds", o.dds,
                  "Fast DDS XML profiles file (config/dds_default.xml, dds_udp.xml, dds_two_hosts.xml)");
  cmd->add_option("--domain", o.domain,
                  "DDS domain id (default: the pipeline's, else $SNNPILOT_DOMAIN_ID, else 0)")
      ->check(CLI::Range(0, 232));
  cmd->add_option("--vehicle", o.vehicle,
                  "vehicle namespace of the topics (rt/<vehicle>/<topic>; default cf1)");
  cmd->add_option("--seconds", o.seconds,
                  "stop after this many seconds (default: until Ctrl-C or a component ends the run)")
      ->check(finite_range(0.0, 1e7));
}

// --set COMPONENT.PARAM=VALUE: one parameter of one component of the pipeline, checked against the
// component's table like a <param> in the file (e.g. the model file of air.xml: --set snn.model=F).
void apply_sets(framework::PipelineSpec& spec, const std::vector<std::string>& sets) {
  for (const auto& kv : sets) {
    auto [key, raw] = parse_key_value(kv, "--set");
    const auto dot = key.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == key.size())
      throw Error("--set " + kv + ": expected COMPONENT.PARAM=VALUE (e.g. --set snn.model=merged.snnw)");
    const std::string name = key.substr(0, dot), param = key.substr(dot + 1);
    framework::ComponentSpec* cs = nullptr;
    std::string names;
    for (auto& c : spec.components) {
      names += (names.empty() ? "" : ", ") + c.name;
      if (c.name == name) cs = &c;
    }
    if (!cs)
      throw Error("--set " + kv + ": the pipeline has no component `" + name + "` (it has: " + names + ")");
    const auto* info = framework::ComponentRegistry::instance().find(cs->type);
    const ParamSpec* ps = nullptr;
    for (const auto& p : info->params)
      if (p.name == param) ps = &p;
    if (!ps)
      throw Error("--set " + kv + ": component `" + name + "` (" + cs->type + ") has no parameter `" + param +
                  "` (see snnpilot component " + cs->type + " --describe)");
    raw.where = {"--set " + kv, 0};
    const ParamSet one = resolve_params({*ps}, {{param, raw}}, "component `" + name + "` (" + cs->type + ")");
    cs->params.set(param, one.values().at(param), raw.where);
  }
}

void apply_overrides(framework::PipelineSpec& spec, const RunOptions& o) {
  apply_sets(spec, o.sets);
  if (!o.dds.empty()) {
    spec.dds.profiles_file = framework::resolve_profiles_file(o.dds, "");
    spec.dds.participant_profile.clear();
  }
  if (o.domain >= 0) spec.dds.domain_id = o.domain;
  if (!o.vehicle.empty()) spec.vehicle = o.vehicle;
}

int run_spec(framework::PipelineSpec spec, const RunOptions& o) {
  Container container(std::move(spec));
  container.start();
  std::optional<std::chrono::milliseconds> limit;
  if (o.seconds > 0) limit = std::chrono::milliseconds(static_cast<std::int64_t>(o.seconds * 1000));
  const int code = container.wait(limit);
  container.stop();
  return code;
}

}  // namespace
}  // namespace snnpilot::cli

using namespace snnpilot;
using namespace snnpilot::cli;

SNNPILOT_CLI_COMMANDS(10, "pipelines", [](CLI::App& root) {
  auto run_opts = std::make_shared<RunOptions>();
  auto* run =
      root.add_subcommand("run", "Run a pipeline file: its components in this process, over Fast DDS");
  run->add_option("pipeline", run_opts->pipeline, "pipeline XML file (pipelines/*.xml)")->required();
  add_common_options(run, *run_opts);
  run->add_option("--set", run_opts->sets,
                  "COMPONENT.PARAM=VALUE: override one component parameter of the file (repeatable), e.g. "
                  "--set snn.model=models/merged.snnw");
  run->callback([run_opts] {
    auto spec = framework::load_pipeline(run_opts->pipeline);
    apply_overrides(spec, *run_opts);
    set_exit_code(run_spec(std::move(spec), *run_opts));
  });

  auto c = std::make_shared<ComponentOptions>();
  auto* comp = root.add_subcommand(
      "component", "Run one component alone (any pipeline can be split across processes this way)");
  comp->add_option("type", c->type, "registered component type (see `snnpilot components`)")->required();
  comp->add_option("--name", c->name, "instance name (default: the type)");
  comp->add_option("-p,--param", c->params, "parameter as key=value (repeatable)");
  comp->add_option("--remap", c->remaps, "topic remap as from=to (repeatable)");
  comp->add_flag("--describe", c->describe, "print the component's parameters and exit");
  add_common_options(comp, c->run);
  comp->callback([c] {
    if (c->describe) {
      const auto* info = framework::ComponentRegistry::instance().find(c->type);
      if (!info) throw Error("unknown component type `" + c->type + "` (see `snnpilot components`)");
      std::cout << info->type << ": " << info->description << "\n" << describe_params(info->params);
      return;
    }
    framework::PipelineSpec spec;
    spec.name = c->type;
    spec.file = "command line";
    spec.components.push_back(framework::component_from_args(c->type, c->name, c->params, c->remaps));
    spec.dds.domain_id = framework::domain_from_env(0);
    apply_overrides(spec, c->run);
    set_exit_code(run_spec(std::move(spec), c->run));
  });

  auto* list = root.add_subcommand("components", "List the registered component types and their parameters");
  list->callback([] {
    auto& reg = framework::ComponentRegistry::instance();
    for (const auto& t : reg.types()) {
      const auto* info = reg.find(t);
      std::cout << t << ": " << info->description << "\n" << describe_params(info->params) << "\n";
    }
  });
});
