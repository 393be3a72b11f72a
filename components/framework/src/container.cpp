#include "snnpilot/framework/container.hpp"

#include <condition_variable>
#include <csignal>
#include <filesystem>
#include <mutex>
#include <set>
#include <thread>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/xml.hpp"
#include "snnpilot/framework/registry.hpp"

#ifndef SNNPILOT_SOURCE_DIR
#define SNNPILOT_SOURCE_DIR "."
#endif

namespace snnpilot::framework {

namespace fs = std::filesystem;

namespace {

std::string known_types() {
  std::string out;
  for (const auto& t : ComponentRegistry::instance().types()) out += (out.empty() ? "" : ", ") + t;
  return out.empty() ? "none registered" : out;
}

const ComponentInfo& info_or_throw(const std::string& type, const SourceLocation& where) {
  const ComponentInfo* info = ComponentRegistry::instance().find(type);
  if (!info) throw Error(where, "unknown component type `" + type + "` (known: " + known_types() + ")");
  return *info;
}

void check_children(const xml::Document& d, const tinyxml2::XMLElement* e,
                    const std::set<std::string>& allowed) {
  for (auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
    if (!allowed.count(c->Name())) {
      std::string list;
      for (auto& a : allowed) list += (list.empty() ? "<" : ", <") + a + ">";
      throw Error(d.at(c), "unexpected element <" + std::string(c->Name()) + "> in <" + e->Name() +
                               "> (allowed: " + list + ")");
    }
  }
}

void check_name(const std::string& what, const std::string& name, const SourceLocation& where) {
  if (name.empty()) throw Error(where, what + " is empty");
  for (char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/'))
      throw Error(where, what + " `" + name + "` may only hold letters, digits, '_' and '/'");
  }
}

// SIGINT/SIGTERM: a flag polled by wait().
std::atomic<bool> g_signalled{false};
extern "C" void on_signal(int) {
  g_signalled.store(true);
}

}  // namespace

std::string resolve_profiles_file(const std::string& file, const std::string& base_dir) {
  if (file.empty()) return file;
  const fs::path p(file);
  if (p.is_absolute()) {
    if (fs::exists(p)) return p.string();
  } else {
    if (!base_dir.empty() && fs::exists(fs::path(base_dir) / p))
      return (fs::path(base_dir) / p).lexically_normal();
    if (fs::exists(p)) return fs::absolute(p).lexically_normal();
    const fs::path in_tree = fs::path(SNNPILOT_SOURCE_DIR) / "config" / p.filename();
    if (fs::exists(in_tree)) return in_tree.string();
  }
  throw Error("Fast DDS profiles file `" + file + "` not found" +
              (base_dir.empty() ? std::string() : " (also looked in " + base_dir + ")"));
}

PipelineSpec load_pipeline(const std::string& path) {
  auto d = xml::load(path, "pipeline");
  const auto* root = d.root();
  check_children(d, root, {"dds", "component"});
  PipelineSpec spec;
  spec.file = path;
  spec.name = xml::attr_or(root, "name", fs::path(path).stem().string());
  spec.vehicle = xml::attr_or(root, "vehicle", "cf1");
  check_name("vehicle", spec.vehicle, d.at(root));
  const std::string base_dir = fs::path(path).parent_path().string();

  if (const auto* dds = root->FirstChildElement("dds")) {
    if (dds->NextSiblingElement("dds"))
      throw Error(d.at(dds->NextSiblingElement("dds")), "more than one <dds>");
    try {
      spec.dds.profiles_file = resolve_profiles_file(xml::attr_or(dds, "profiles", ""), base_dir);
    } catch (const Error& e) {
      throw Error(d.at(dds), e.message());
    }
    spec.dds.participant_profile = xml::attr_or(dds, "participant", "");
    const std::string domain = xml::attr_or(dds, "domain", "");
    if (!domain.empty()) {
      auto [k, raw] = std::pair<std::string, RawParam>{"domain", {domain, d.at(dds)}};
      ParamTable t{param_int("domain", 0, "", 0, 232, "DDS domain id")};
      spec.dds.domain_id = static_cast<int>(resolve_params(t, {{k, raw}}, "<dds>").get_int("domain"));
    } else {
      spec.dds.domain_id = domain_from_env(0);
    }
  } else {
    spec.dds.domain_id = domain_from_env(0);
  }

  std::set<std::string> names;
  for (auto* c = root->FirstChildElement("component"); c; c = c->NextSiblingElement("component")) {
    check_children(d, c, {"param", "remap"});
    ComponentSpec cs;
    cs.where = d.at(c);
    cs.type = xml::required_attr(d, c, "type");
    const ComponentInfo& info = info_or_throw(cs.type, cs.where);
    cs.name = xml::attr_or(c, "name", cs.type);
    check_name("component name", cs.name, cs.where);
    if (!names.insert(cs.name).second)
      throw Error(cs.where,
                  "component name `" + cs.name + "` is used twice; give each a distinct name=\"...\"");
    const std::string context = "component `" + cs.name + "` (" + cs.type + ")";
    auto raw = xml::read_params(d, c);
    try {
      cs.params = resolve_params(info.params, raw, context);
    } catch (const Error& e) {
      // A missing parameter has no line of its own: point at the component element.
      if (e.where().file.empty()) throw Error(cs.where, e.message());
      throw;
    }
    for (auto* r = c->FirstChildElement("remap"); r; r = r->NextSiblingElement("remap")) {
      const std::string from = xml::required_attr(d, r, "from");
      const std::string to = xml::required_attr(d, r, "to");
      check_name("remap target", to, d.at(r));
      cs.remaps[from] = to;
    }
    spec.components.push_back(std::move(cs));
  }
  if (spec.components.empty()) throw Error(d.at(root), "the pipeline has no <component>");
  return spec;
}

ComponentSpec component_from_args(const std::string& type, const std::string& name,
                                  const std::vector<std::string>& params,
                                  const std::vector<std::string>& remaps) {
  ComponentSpec cs;
  cs.where = {"command line", 0};
  cs.type = type;
  const ComponentInfo& info = info_or_throw(type, {});
  cs.name = name.empty() ? type : name;
  check_name("component name", cs.name, {});
  RawParams raw;
  for (const auto& kv : params) {
    auto [k, v] = parse_key_value(kv, "--param");
    if (raw.count(k)) throw Error("--param " + k + " given twice");
    raw[k] = v;
  }
  cs.params = resolve_params(info.params, raw, "component `" + cs.name + "` (" + type + ")");
  for (const auto& kv : remaps) {
    auto [from, to] = parse_key_value(kv, "--remap");
    check_name("remap target", to.text, {});
    cs.remaps[from] = to.text;
  }
  return cs;
}

Container::Container(PipelineSpec spec) : spec_(std::move(spec)) {}

Container::~Container() {
  stop();
}

void Container::request_stop(int exit_code) {
  if (exit_code != 0) exit_code_.store(exit_code);
  stop_requested_.store(true);
}

void Container::start() {
  if (started_) return;
  started_ = true;
  participant_ = std::make_shared<Participant>(spec_.dds);
  for (const auto& cs : spec_.components) {
    const ComponentInfo& info = info_or_throw(cs.type, cs.where);
    auto component = info.create();
    ComponentContext ctx;
    ctx.participant = participant_;
    ctx.name = cs.name;
    ctx.type = cs.type;
    ctx.vehicle = spec_.vehicle;
    ctx.remaps = cs.remaps;
    ctx.params = cs.params;
    ctx.request_shutdown = [this](int code) { request_stop(code); };
    auto t = component->configure(std::move(ctx));
    components_.push_back(std::move(component));
    if (!t.ok) {
      stop();
      throw Error(cs.where, "component `" + cs.name + "` (" + cs.type + ") failed to configure: " + t.error);
    }
  }
  for (std::size_t i = 0; i < components_.size(); ++i) {
    auto t = components_[i]->activate();
    if (!t.ok) {
      const auto& cs = spec_.components[i];
      stop();
      throw Error(cs.where, "component `" + cs.name + "` (" + cs.type + ") failed to activate: " + t.error);
    }
  }
}

int Container::wait(std::optional<std::chrono::milliseconds> max_duration, bool handle_signals) {
  using Clock = std::chrono::steady_clock;
  const auto end = max_duration ? Clock::now() + *max_duration : Clock::time_point::max();
  struct sigaction old_int {
  }, old_term{};
  if (handle_signals) {
    g_signalled.store(false);
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  while (!stop_requested_.load() && !(handle_signals && g_signalled.load()) && Clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (handle_signals) {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
  return exit_code_.load();
}

void Container::stop() {
  for (auto it = components_.rbegin(); it != components_.rend(); ++it) {
    if ((*it)->active()) (*it)->deactivate();
  }
  for (auto it = components_.rbegin(); it != components_.rend(); ++it) (*it)->shutdown();
  components_.clear();
  participant_.reset();
}

Component* Container::find(const std::string& name) {
  for (auto& c : components_)
    if (c->name() == name) return c.get();
  return nullptr;
}

}  // namespace snnpilot::framework
