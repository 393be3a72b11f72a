// snnpilot demo: snnpilot's main job. Until the end-to-end pipeline (record → train → merge → prune →
// DAgger → evaluate) lands, it runs the hello pipeline so that `make demo` proves the build and the
// middleware work on this machine.
#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "snnpilot/framework/container.hpp"

using namespace snnpilot;

SNNPILOT_CLI_COMMANDS(90, "demo", [](CLI::App& root) {
  auto* demo = root.add_subcommand("demo", "Run the demo (for now: the hello pipeline over Fast DDS)");
  demo->callback([] {
    const std::string path = std::string(SNNPILOT_SOURCE_DIR) + "/pipelines/hello.xml";
    std::cout << "snnpilot demo: running " << path << "\n";
    framework::Container c(framework::load_pipeline(path));
    c.start();
    const int code = c.wait(std::chrono::milliseconds(30000));
    c.stop();
    cli::set_exit_code(code);
  });
});
