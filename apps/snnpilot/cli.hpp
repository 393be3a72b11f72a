// The snnpilot command line: one CLI11 app; every cmd_*.cpp adds its subcommands through
// SNNPILOT_CLI_COMMANDS, so commands live beside each other without a central list.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace snnpilot::cli {

/// Adds subcommands to the root app. `order` sorts the groups in --help.
using CommandAdder = std::function<void(CLI::App& root)>;

struct CommandGroup {
  int order;
  std::string name;
  CommandAdder add;
};

/// Registers a group of subcommands; called from static initialisers in cmd_*.cpp.
int register_commands(int order, std::string name, CommandAdder add);

/// The process exit code a subcommand's callback sets (0 when it never does).
void set_exit_code(int code);
int exit_code();

}  // namespace snnpilot::cli

#define SNNPILOT_CLI_CONCAT2(a, b) a##b
#define SNNPILOT_CLI_CONCAT(a, b) SNNPILOT_CLI_CONCAT2(a, b)
/// SNNPILOT_CLI_COMMANDS(order, "name", [](CLI::App& root) { ... });
#define SNNPILOT_CLI_COMMANDS(order, name, ...)                              \
  static const int SNNPILOT_CLI_CONCAT(snnpilot_cli_registered_, __LINE__) = \
      ::snnpilot::cli::register_commands(order, name, __VA_ARGS__)
