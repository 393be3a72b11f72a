// snnpilot: neuromorphic attitude estimation and control for tiny drones.
#include <algorithm>
#include <exception>
#include <iostream>
#include <vector>

#include "cli.hpp"

namespace snnpilot::cli {
namespace {
std::vector<CommandGroup>& groups() {
  static std::vector<CommandGroup> all;
  return all;
}
int g_exit_code = 0;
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
