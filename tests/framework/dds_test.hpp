// A fixture for components over real Fast DDS in one process: one participant, a vehicle name of the test's
// own (so tests running at the same time never share a topic), and the context a test component is
// configured with.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "snnpilot/framework/component.hpp"
#include "test_util.hpp"

namespace snnpilot::test {

class DdsTest : public ::testing::Test {
 protected:
  explicit DdsTest(const std::string& vehicle_tag = "t")
      : participant_(std::make_shared<framework::Participant>(framework::DdsConfig{})),
        vehicle_(unique_vehicle(vehicle_tag)) {}

  /// The context of a component named `name` of type "test" on this participant and vehicle.
  framework::ComponentContext ctx(const std::string& name) {
    framework::ComponentContext c;
    c.participant = participant_;
    c.name = name;
    c.type = "test";
    c.vehicle = vehicle_;
    return c;
  }

  /// Configures `c` as `name` and activates it; the failure names the transition and its error.
  ::testing::AssertionResult up(framework::Component& c, const std::string& name) {
    const auto configured = c.configure(ctx(name));
    if (!configured.ok) return ::testing::AssertionFailure() << name << ": configure: " << configured.error;
    const auto activated = c.activate();
    if (!activated.ok) return ::testing::AssertionFailure() << name << ": activate: " << activated.error;
    return ::testing::AssertionSuccess();
  }

  std::shared_ptr<framework::Participant> participant_;
  std::string vehicle_;
};

}  // namespace snnpilot::test
