// The snnpilot command line: one CLI11 app; every cmd_*.cpp adds its subcommands through
// SNNPILOT_CLI_COMMANDS, so commands live beside each other without a central list.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <stdexcept>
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

/// A finite number in [lo, hi]. (CLI::Range lets `nan` through, since every comparison with NaN is false,
/// and `inf` through an open top.)
inline CLI::Validator finite_range(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi)
          return "`" + s + "` is not a number in [" + CLI::detail::to_string(lo) + ", " +
                 CLI::detail::to_string(hi) + "]";
        return std::string();
      },
      "FLOAT in [" + CLI::detail::to_string(lo) + " - " + CLI::detail::to_string(hi) + "]");
}

/// A whole number in [0, hi] written as digits only: an unsigned option would take `-1` as 2^64 - 1.
inline CLI::Validator whole_upto(std::uint64_t hi) {
  return CLI::Validator(
      [hi](std::string& s) -> std::string {
        const bool digits = !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
        if (!digits || s.size() > 19 || std::strtoull(s.c_str(), nullptr, 10) > hi)
          return "`" + s + "` is not a whole number in [0, " + std::to_string(hi) + "]";
        return std::string();
      },
      "UINT in [0 - " + std::to_string(hi) + "]");
}
/// Model versions and seeds: at most 2^53 (exact in a double, so JSON and status values carry them).
inline constexpr std::uint64_t kMaxVersionOrSeed = 1ull << 53;

/// `--prime-steps`: take-off priming of the flown networks (docs/method.md, "Take-off priming").
inline void add_prime_steps_option(CLI::App* cmd, int& steps) {
  cmd->add_option("--prime-steps", steps,
                  "steps each network is primed on a flight's first input, its integrators then zeroed "
                  "(docs/method.md \"Take-off priming\"); 0 flies it from the zero state")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
}

/// Refuses an output that would replace or sit inside what the command reads: `out` (given as
/// `out_option`) must not be the same path as any input, nor a folder holding one, nor inside an input
/// folder. Paths are compared after resolving `.`, `..` and links, so `./a.snnw` and `a.snnw` are the same.
inline void refuse_overwrite(const std::string& out_option, const std::string& out,
                             const std::vector<std::pair<std::string, std::string>>& inputs) {
  namespace fs = std::filesystem;
  const auto resolved = [](const std::string& p) {  // links resolved where it can, else just made absolute
    std::error_code ec;
    const fs::path r = fs::weakly_canonical(p, ec);
    return ec ? fs::absolute(p).lexically_normal() : r;
  };
  const auto within = [](const fs::path& inner, const fs::path& outer) {
    auto a = inner.begin(), b = outer.begin();
    for (; b != outer.end(); ++a, ++b)
      if (a == inner.end() || *a != *b) return false;
    return true;
  };
  const fs::path o = resolved(out);
  for (const auto& [option, in] : inputs) {
    if (in.empty()) continue;
    const fs::path i = resolved(in);
    if (within(o, i) || within(i, o))
      throw std::runtime_error(out_option + " " + out + " would " + (o == i ? "overwrite" : "mix with") +
                               " " + option + " " + in +
                               ", which this command reads; write it somewhere else");
  }
}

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
