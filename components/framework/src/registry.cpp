#include "snnpilot/framework/registry.hpp"

#include "snnpilot/common/error.hpp"

namespace snnpilot::framework {

ComponentRegistry& ComponentRegistry::instance() {
  static ComponentRegistry registry;
  return registry;
}

void ComponentRegistry::add(ComponentInfo info) {
  if (types_.count(info.type)) throw Error("component type `" + info.type + "` is registered twice");
  std::string type = info.type;
  types_.emplace(std::move(type), std::move(info));
}

const ComponentInfo* ComponentRegistry::find(const std::string& type) const {
  auto it = types_.find(type);
  return it == types_.end() ? nullptr : &it->second;
}

std::vector<std::string> ComponentRegistry::types() const {
  std::vector<std::string> out;
  for (const auto& [t, _] : types_) out.push_back(t);
  return out;
}

}  // namespace snnpilot::framework
