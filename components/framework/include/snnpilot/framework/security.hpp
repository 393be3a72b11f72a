// DDS Security set-up for a ground/air deployment (`snnpilot security init`).
//
// Makes, with the openssl command: a certificate authority; an identity (key + certificate signed by the
// CA) for `ground` and for `air`; governance (authentication, access control and encryption on every
// topic) and permissions (air may publish only its sensor, estimate, torque, sample and status topics;
// only ground may publish weights and setpoints), both signed by the CA; and a Fast DDS profiles file per
// side that turns on the builtin PKI-DH, Access-Permissions and AES-GCM-GMAC plugins.
#pragma once

#include <string>
#include <vector>

namespace snnpilot::framework {

struct SecurityInitOptions {
  std::string out_dir;  // created; a set-up already there is replaced only with `force`
  bool force = false;   // replace an existing CA and identities (what they signed no longer verifies)
  /// Letters, digits, spaces and . _ - (1-64): it goes into certificate subjects and signed XML.
  std::string organisation = "snnpilot";
  int valid_days = 3650;
  /// Empty: the profiles use the builtin transports (one host, shared memory + UDP). Otherwise the
  /// two-host UDP unicast set-up with these addresses as initial peers and the interface whitelist
  /// (IPv4 dotted quads or host names).
  std::vector<std::string> peers;
  /// Appended to the profile names (snnpilot_secure_ground<suffix>): two set-ups loaded in one process
  /// need distinct names.
  std::string profile_suffix;
};

struct SecurityFiles {
  std::string ca_cert, governance, permissions;
  std::string ground_profile, air_profile;  // Fast DDS profiles files
  std::string ground_subject, air_subject;  // RFC 2253 subjects as in permissions.xml
};

/// Topics each side may publish (DDS topic name patterns, fnmatch style).
std::vector<std::string> air_publish_topics();
std::vector<std::string> ground_publish_topics();

/// Throws Error naming the option and the form it must have when a value would not go into a
/// certificate subject, an XML file or a profile name as written.
void check_security_options(const SecurityInitOptions& options);

/// Checks the options, then creates everything; throws Error naming the openssl step that failed and its
/// message, or the existing CA key when `force` is not given.
SecurityFiles security_init(const SecurityInitOptions& options);

/// Runs a program with arguments (no shell); returns its exit code, stderr+stdout in `output`.
int run_program(const std::vector<std::string>& argv, std::string& output);

}  // namespace snnpilot::framework
