// The container: builds a whole pipeline from an XML file and runs it in this process.
//
//   <pipeline name="hello" vehicle="cf1">
//     <dds profiles="../config/dds_default.xml" participant="snnpilot_default" domain="0"/>
//     <component type="hello_talker" name="talker">
//       <param name="rate_hz" value="20"/>
//       <remap from="chatter" to="hello"/>
//     </component>
//   </pipeline>
//
// Everything is checked before anything starts: a malformed file, an unknown element or component type,
// a missing or badly typed parameter each throw Error naming the file and line.
#pragma once

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "snnpilot/common/params.hpp"
#include "snnpilot/framework/component.hpp"
#include "snnpilot/framework/participant.hpp"

namespace snnpilot::framework {

struct ComponentSpec {
  std::string type;
  std::string name;
  ParamSet params;
  std::map<std::string, std::string> remaps;
  SourceLocation where;
};

struct PipelineSpec {
  std::string name;
  std::string vehicle = "cf1";
  DdsConfig dds;
  std::vector<ComponentSpec> components;
  std::string file;
};

/// Parses and validates a pipeline file against the registry (throws Error with file:line).
PipelineSpec load_pipeline(const std::string& path);

/// Validates one component given on the command line (`snnpilot component TYPE --param k=v`).
ComponentSpec component_from_args(const std::string& type, const std::string& name,
                                  const std::vector<std::string>& params,
                                  const std::vector<std::string>& remaps);

/// Resolves a Fast DDS profile file name: as given if it exists, else relative to `base_dir`, else
/// `config/<name>` in the source tree. Throws Error when none exists.
std::string resolve_profiles_file(const std::string& file, const std::string& base_dir);

class Container {
 public:
  explicit Container(PipelineSpec spec);
  ~Container();

  /// Creates the participant, then configures and activates every component in file order.
  /// On any failure, everything started is shut down and Error names the component and the reason.
  void start();
  /// Blocks until a component requests shutdown, stop() is called, SIGINT/SIGTERM arrives (when
  /// handle_signals), or `max_duration` passes. Returns the exit code (0, or a component's request).
  int wait(std::optional<std::chrono::milliseconds> max_duration = std::nullopt, bool handle_signals = true);
  /// Deactivates and shuts down all components (reverse order), then the participant. Idempotent.
  void stop();

  Component* find(const std::string& name);
  const std::vector<std::unique_ptr<Component>>& components() const { return components_; }
  std::shared_ptr<Participant> participant() const { return participant_; }
  const PipelineSpec& spec() const { return spec_; }

  /// Requests the end of wait() from any thread (also what components' request_shutdown does).
  void request_stop(int exit_code);

 private:
  PipelineSpec spec_;
  std::shared_ptr<Participant> participant_;
  std::vector<std::unique_ptr<Component>> components_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<int> exit_code_{0};
  bool started_ = false;
};

}  // namespace snnpilot::framework
