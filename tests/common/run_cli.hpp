// Runs a command, or the `snnpilot` binary of this build (SNNPILOT_CLI, set by the test target), as a real
// process.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace snnpilot::test {

struct CliResult {
  int code = -1;    ///< the exit code; -1 when it did not run or ended by a signal
  std::string out;  ///< stdout and stderr together
};

/// `command` run by the shell with no standard input; its stdout and stderr together.
inline CliResult run_command(const std::string& command) {
  const std::string cmd = command + " 2>&1 </dev/null";
  CliResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

#ifdef SNNPILOT_CLI
/// `snnpilot ARGS` (ARGS as a shell would split them) with no standard input.
inline CliResult run_cli(const std::string& args) {
  return run_command(std::string(SNNPILOT_CLI) + " " + args);
}
#endif

}  // namespace snnpilot::test
