// Two test hosts on this machine: network namespaces joined by a veth pair (scripts/netns-link), the
// addresses of config/dds_two_hosts.xml. Removed on destruction.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "process.hpp"

namespace snnpilot::test {

class Link {
 public:
  /// `tag` keeps the namespaces of tests running at the same time apart (at most 8 characters).
  explicit Link(const std::string& log_prefix, const std::string& tag = "snn")
      : prefix_(tag + std::to_string(::getpid() % 100000)) {
    rc_ = std::system((script() + " up " + prefix_ + " 2>" + log_prefix + ".err").c_str());
  }
  ~Link() { std::system((script() + " down " + prefix_).c_str()); }
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;
  bool ok() const { return rc_ == 0; }
  /// `argv` run inside the namespace of `side` ("ground" or "air").
  std::vector<std::string> in(const std::string& side, std::vector<std::string> argv) const {
    std::vector<std::string> out{"/usr/sbin/ip", "netns", "exec", prefix_ + "_" + side};
    out.insert(out.end(), argv.begin(), argv.end());
    return out;
  }
  /// Takes the link down (the air side keeps running) / brings it back; true on success.
  bool cut() const { return std::system((script() + " cut " + prefix_).c_str()) == 0; }
  bool restore() const { return std::system((script() + " restore " + prefix_).c_str()) == 0; }

 private:
  static std::string script() { return source_path("scripts/netns-link"); }
  std::string prefix_;
  int rc_ = -1;
};

}  // namespace snnpilot::test
