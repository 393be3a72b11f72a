#include "snnpilot/framework/security.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <regex>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/file.hpp"

namespace snnpilot::framework {

namespace fs = std::filesystem;

// pipelines/air.xml keeps its internal topics on the air identity: the SNN's and the expert's torques and
// the expert's attitude (torque_snn, torque_expert, attitude_expert), and the ground link's `setpoint`; the
// ground's commands arrive as setpoint_ground, which only the ground may publish. The air publishes the
// blob it flies (weights_flying) and its verdict on each one pushed (weights_verdict); only the ground
// publishes new ones (weights).
std::vector<std::string> air_publish_topics() {
  return {"rt/*/imu",      "rt/*/pose",           "rt/*/attitude",       "rt/*/attitude_*",
          "rt/*/torque",   "rt/*/torque_*",       "rt/*/sample",         "rt/*/status",
          "rt/*/setpoint", "rt/*/weights_flying", "rt/*/weights_verdict"};
}
std::vector<std::string> ground_publish_topics() {
  return {"rt/*/setpoint", "rt/*/setpoint_ground", "rt/*/weights", "rt/*/status"};
}

int run_program(const std::vector<std::string>& argv, std::string& output) {
  int pipefd[2];
  if (::pipe(pipefd) != 0) throw Error("pipe() failed");
  const pid_t pid = ::fork();
  if (pid < 0) throw Error("fork() failed");
  if (pid == 0) {
    ::dup2(pipefd[1], 1);
    ::dup2(pipefd[1], 2);
    ::close(pipefd[0]);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  ::close(pipefd[1]);
  output.clear();
  std::array<char, 4096> buf;
  ssize_t n;
  while ((n = ::read(pipefd[0], buf.data(), buf.size())) > 0)
    output.append(buf.data(), static_cast<std::size_t>(n));
  ::close(pipefd[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

namespace {

std::string openssl(const std::vector<std::string>& args, const std::string& step) {
  std::vector<std::string> argv{"openssl"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::string out;
  const int rc = run_program(argv, out);
  if (rc == 127)
    throw Error("security init: the `openssl` command is missing (scripts/install-deps installs it)");
  if (rc != 0)
    throw Error("security init: openssl failed to " + step + " (exit " + std::to_string(rc) + "): " + out);
  return out;
}

void write(const fs::path& p, const std::string& text) {
  files::write_file_atomically(p.string(), text);
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

std::string make_identity(const fs::path& dir, const std::string& who, const std::string& org, int days) {
  const auto key = (dir / (who + "_key.pem")).string();
  const auto csr = (dir / (who + ".csr")).string();
  const auto cert = (dir / (who + "_cert.pem")).string();
  openssl({"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", key}, "make the " + who + " key");
  openssl({"req", "-new", "-key", key, "-out", csr, "-subj", "/C=NL/O=" + org + "/CN=" + who},
          "make the " + who + " certificate request");
  openssl({"x509", "-req", "-in", csr, "-CA", (dir / "ca_cert.pem").string(), "-CAkey",
           (dir / "ca_key.pem").string(), "-CAcreateserial", "-out", cert, "-days", std::to_string(days),
           "-sha256"},
          "sign the " + who + " certificate");
  fs::remove(csr);
  // The permissions file must name the subject exactly as Fast DDS reads it: RFC 2253 order.
  std::string subject = trim(openssl({"x509", "-in", cert, "-noout", "-subject", "-nameopt", "RFC2253"},
                                     "read the " + who + " subject"));
  if (subject.rfind("subject=", 0) == 0) subject = trim(subject.substr(8));
  return subject;
}

std::string topics_xml(const std::vector<std::string>& topics) {
  std::string s;
  for (const auto& t : topics) s += "            <topic>" + t + "</topic>\n";
  return s;
}

std::string grant(const std::string& name, const std::string& subject,
                  const std::vector<std::string>& publish) {
  return "    <grant name=\"" + name + "\">\n      <subject_name>" + subject +
         "</subject_name>\n"
         "      <validity>\n        <not_before>2020-01-01T00:00:00</not_before>\n"
         "        <not_after>2099-01-01T00:00:00</not_after>\n      </validity>\n"
         "      <allow_rule>\n        <domains><id_range><min>0</min><max>232</max></id_range></domains>\n"
         "        <publish>\n          <topics>\n" +
         topics_xml(publish) +
         "          </topics>\n        </publish>\n"
         "        <subscribe>\n          <topics>\n            <topic>*</topic>\n          </topics>\n"
         "        </subscribe>\n      </allow_rule>\n      <default>DENY</default>\n    </grant>\n";
}

const char* kGovernance = R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- snnpilot: every participant authenticates; every topic is access-controlled and encrypted. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";

std::string property(const std::string& name, const std::string& value) {
  return "          <property><name>" + name + "</name><value>" + value + "</value></property>\n";
}

std::string profile(const fs::path& dir, const std::string& who, const std::vector<std::string>& peers,
                    const std::string& suffix) {
  // Fast DDS takes file://PATH (an absolute path gives three slashes).
  const auto file = [&](const std::string& f) { return "file://" + (dir / f).string(); };
  std::string transport, builtin, weights_writer, use_builtin = "true";
  if (!peers.empty()) {
    transport =
        "    <transport_descriptors>\n      <transport_descriptor>\n"
        "        <transport_id>snnpilot_link</transport_id>\n        <type>UDPv4</type>\n"
        "        <sendBufferSize>4194304</sendBufferSize>\n"
        "        <receiveBufferSize>4194304</receiveBufferSize>\n        <interfaceWhiteList>\n";
    for (const auto& p : peers) transport += "          <address>" + p + "</address>\n";
    transport +=
        "        </interfaceWhiteList>\n      </transport_descriptor>\n    </transport_descriptors>\n";
    // The rest of the link's set-up is config/dds_two_hosts.xml's (its comments say why): a 20 s lease
    // that rides out a short cut, 4 MB socket buffers, and the weights writer throttled.
    builtin =
        "        <builtin>\n"
        "          <discovery_config>\n"
        "            <leaseDuration><sec>20</sec></leaseDuration>\n"
        "            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>\n"
        "          </discovery_config>\n          "
        "<metatrafficUnicastLocatorList><locator/></metatrafficUnicastLocatorList>\n"
        "          <initialPeersList>\n";
    for (const auto& p : peers)
      builtin += "            <locator><udpv4><address>" + p + "</address></udpv4></locator>\n";
    builtin +=
        "          </initialPeersList>\n        </builtin>\n"
        "        <sendSocketBufferSize>4194304</sendSocketBufferSize>\n"
        "        <listenSocketBufferSize>4194304</listenSocketBufferSize>\n"
        "        <userTransports><transport_id>snnpilot_link</transport_id></userTransports>\n";
    use_builtin = "false";
    weights_writer =
        "    <!-- the `weights` QoS profile for this link (every policy restated: an XML profile\n"
        "         replaces the code's): reliable, TRANSIENT_LOCAL, keep last 1, asynchronous through a\n"
        "         128 KB / 5 ms throughput controller so a blob never starves the 500 Hz topics -->\n"
        "    <data_writer profile_name=\"snnpilot.weights\">\n"
        "      <qos>\n"
        "        <reliability><kind>RELIABLE</kind></reliability>\n"
        "        <durability><kind>TRANSIENT_LOCAL</kind></durability>\n"
        "        <publishMode><kind>ASYNCHRONOUS</kind></publishMode>\n"
        "      </qos>\n"
        "      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>\n"
        "      <throughputController>\n"
        "        <bytesPerPeriod>131072</bytesPerPeriod>\n"
        "        <periodMillisecs>5</periodMillisecs>\n"
        "      </throughputController>\n"
        "    </data_writer>\n";
  }
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<!-- snnpilot " +
         who +
         " side with DDS Security on (made by `snnpilot security init`). -->\n"
         "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n  <profiles>\n" +
         transport + "    <participant profile_name=\"snnpilot_secure_" + who + suffix +
         "\">\n      <rtps>\n" + "        <name>snnpilot_" + who + "</name>\n" + builtin +
         "        <useBuiltinTransports>" + use_builtin +
         "</useBuiltinTransports>\n        <propertiesPolicy>\n          <properties>\n" +
         property("dds.sec.auth.plugin", "builtin.PKI-DH") +
         property("dds.sec.auth.builtin.PKI-DH.identity_ca", file("ca_cert.pem")) +
         property("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(who + "_cert.pem")) +
         property("dds.sec.auth.builtin.PKI-DH.private_key", file(who + "_key.pem")) +
         property("dds.sec.access.plugin", "builtin.Access-Permissions") +
         property("dds.sec.access.builtin.Access-Permissions.permissions_ca", file("ca_cert.pem")) +
         property("dds.sec.access.builtin.Access-Permissions.governance", file("governance.p7s")) +
         property("dds.sec.access.builtin.Access-Permissions.permissions", file("permissions.p7s")) +
         property("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC") +
         "          </properties>\n        </propertiesPolicy>\n      </rtps>\n    </participant>\n" +
         weights_writer + "  </profiles>\n</dds>\n";
}

}  // namespace

void check_security_options(const SecurityInitOptions& o) {
  if (o.out_dir.empty()) throw Error("security init: no output folder given");
  static const std::regex org("[A-Za-z0-9][A-Za-z0-9 ._-]{0,63}");
  if (!std::regex_match(o.organisation, org))
    throw Error("security init: --org `" + o.organisation.substr(0, 80) +
                "` is not an organisation name: 1-64 letters, digits, spaces, `.`, `_` or `-`, starting with "
                "a letter or digit (it is written into certificate subjects and signed XML)");
  static const std::regex ipv4(
      R"((25[0-5]|2[0-4][0-9]|1?[0-9]?[0-9])(\.(25[0-5]|2[0-4][0-9]|1?[0-9]?[0-9])){3})");
  static const std::regex host(
      "[A-Za-z0-9]([A-Za-z0-9-]{0,61}[A-Za-z0-9])?(\\.[A-Za-z0-9]([A-Za-z0-9-]{0,61}[A-Za-z0-9])?)*");
  for (const auto& p : o.peers) {
    const bool numeric = !p.empty() && p.find_first_not_of("0123456789.") == std::string::npos;
    if (p.size() > 253 || !(numeric ? std::regex_match(p, ipv4) : std::regex_match(p, host)))
      throw Error("security init: --peers `" + p.substr(0, 80) +
                  "` is not an IPv4 address (a.b.c.d, each 0-255) or a host name");
  }
  static const std::regex suffix("[A-Za-z0-9_]{0,32}");
  if (!std::regex_match(o.profile_suffix, suffix))
    throw Error("security init: profile suffix `" + o.profile_suffix.substr(0, 80) +
                "` must be up to 32 letters, digits or `_`");
}

SecurityFiles security_init(const SecurityInitOptions& o) {
  check_security_options(o);
  const fs::path dir = fs::absolute(o.out_dir);
  const auto ca_key = (dir / "ca_key.pem").string(), ca_cert = (dir / "ca_cert.pem").string();
  if (!o.force && fs::exists(ca_key))
    throw Error(
        "security init: " + ca_key +
        " exists: a new CA would leave every identity and file it signed unverifiable; choose another "
        "--out, or give --force to replace the set-up");
  fs::create_directories(dir);
  openssl({"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", ca_key}, "make the CA key");
  openssl({"req", "-x509", "-new", "-key", ca_key, "-out", ca_cert, "-days", std::to_string(o.valid_days),
           "-sha256", "-subj", "/C=NL/O=" + o.organisation + "/CN=" + o.organisation + " CA"},
          "make the CA certificate");
  SecurityFiles f;
  f.ca_cert = ca_cert;
  f.ground_subject = make_identity(dir, "ground", o.organisation, o.valid_days);
  f.air_subject = make_identity(dir, "air", o.organisation, o.valid_days);

  write(dir / "governance.xml", kGovernance);
  write(dir / "permissions.xml",
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        "<!-- snnpilot: only ground publishes weights and setpoints; air publishes what it measures and "
        "does. -->\n"
        "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
        "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
        "omg_shared_ca_permissions.xsd\">\n  <permissions>\n" +
            grant("ground", f.ground_subject, ground_publish_topics()) +
            grant("air", f.air_subject, air_publish_topics()) + "  </permissions>\n</dds>\n");
  for (const std::string doc : {"governance", "permissions"}) {
    openssl({"smime", "-sign", "-text", "-in", (dir / (doc + ".xml")).string(), "-out",
             (dir / (doc + ".p7s")).string(), "-signer", ca_cert, "-inkey", ca_key},
            "sign " + doc + ".xml");
  }
  f.governance = (dir / "governance.p7s").string();
  f.permissions = (dir / "permissions.p7s").string();
  f.ground_profile = (dir / "dds_secure_ground.xml").string();
  f.air_profile = (dir / "dds_secure_air.xml").string();
  write(f.ground_profile, profile(dir, "ground", o.peers, o.profile_suffix));
  write(f.air_profile, profile(dir, "air", o.peers, o.profile_suffix));
  return f;
}

}  // namespace snnpilot::framework
