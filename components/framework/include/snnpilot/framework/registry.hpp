// Components are registered by type name, not mained (ROS 2 composition): a pipeline file or
// `snnpilot component TYPE` creates them through this registry.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "snnpilot/common/params.hpp"
#include "snnpilot/framework/component.hpp"

namespace snnpilot::framework {

struct ComponentInfo {
  std::string type;
  std::string description;  // one line: what it does, what it subscribes and publishes
  ParamTable params;
  std::function<std::unique_ptr<Component>()> create;
};

class ComponentRegistry {
 public:
  static ComponentRegistry& instance();

  /// Adds a type; a second registration of the same name is a programming error (throws).
  void add(ComponentInfo info);
  /// nullptr when unknown.
  const ComponentInfo* find(const std::string& type) const;
  std::vector<std::string> types() const;

 private:
  std::map<std::string, ComponentInfo> types_;
};

namespace detail {
template <class C>
int register_component(const char* type, const char* description) {
  ComponentRegistry::instance().add({type, description, C::parameters(),
                                     []() -> std::unique_ptr<Component> { return std::make_unique<C>(); }});
  return 0;
}
}  // namespace detail

}  // namespace snnpilot::framework

/// SNNPILOT_REGISTER_COMPONENT(MyComponent, "my_type", "what it does");
/// MyComponent needs `static snnpilot::ParamTable parameters()`. Put it in the component's .cpp; the
/// component library is an OBJECT library (snnpilot_add_component) so the registration is never dropped.
#define SNNPILOT_REGISTER_COMPONENT(Class, type_name, description) \
  [[maybe_unused]] static const int snnpilot_registered_##Class =  \
      ::snnpilot::framework::detail::register_component<Class>(type_name, description)
