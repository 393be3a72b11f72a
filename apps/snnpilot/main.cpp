// snnpilot: neuromorphic attitude estimation and control for tiny drones.
#include <algorithm>
#include <exception>
#include <iostream>
#include <numeric>
#include <string>
#include <vector>

#include "cli.hpp"

namespace snnpilot::cli {
namespace {
std::vector<CommandGroup>& groups() {
  static std::vector<CommandGroup> all;
  return all;
}
int g_exit_code = 0;

// Levenshtein distance, for naming the command a mistyped one was probably meant to be.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// A command word that names no command of its group (`snnpilot flyy`, `snnpilot weights verfy`): CLI11
// would only say "A subcommand is required". Returns the message naming it, the group's commands and the
// nearest one; empty when every command word is known.
std::string unknown_command(const CLI::App& app, int argc, char** argv) {
  const CLI::App* group = &app;
  std::string path = "snnpilot";
  for (int i = 1; i < argc && !group->get_subcommands({}).empty(); ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') return {};
    std::string names, nearest;
    std::size_t best = word.size();
    const CLI::App* next = nullptr;
    for (const CLI::App* sub : group->get_subcommands({})) {
      const std::string& n = sub->get_name();
      if (n == word) next = sub;
      names += (names.empty() ? "" : ", ") + n;
      const std::size_t d = edit_distance(word, n);
      if (d < best && d <= 2) best = d, nearest = n;
    }
    if (!next)
      return "unknown command `" + word + "`" +
             (nearest.empty() ? "" : " (did you mean `" + nearest + "`?)") + "; the commands of " + path +
             " are " + names + " (" + path + " --help)";
    group = next;
    path += " " + word;
  }
  return {};
}
}  // namespace

int register_commands(int order, std::string name, CommandAdder add) {
  groups().push_back({order, std::move(name), std::move(add)});
  return static_cast<int>(groups().size());
}
void set_exit_code(int code) {
  g_exit_code = code;
}
int exit_code() {
  return g_exit_code;
}

}  // namespace snnpilot::cli

int main(int argc, char** argv) {
  using namespace snnpilot::cli;
  CLI::App app{
      "snnpilot: spiking neural networks that estimate attitude and control a Crazyflie at 500 Hz.\n"
      "Record flights, train, merge and prune networks, fly them in simulation or on the drone, over Fast "
      "DDS."};
  app.require_subcommand(1);
  app.fallthrough(false);
  auto all = groups();
  std::stable_sort(all.begin(), all.end(), [](auto& a, auto& b) { return a.order < b.order; });
  for (auto& g : all) g.add(app);
  if (const std::string msg = unknown_command(app, argc, argv); !msg.empty()) {
    std::cerr << "snnpilot: error: " << msg << "\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "snnpilot: error: " << e.what() << "\n";
    return 1;
  }
  return exit_code();
}
