#include "snnpilot/framework/security.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <regex>

#include <tinyxml2.h>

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

// An openssl -subj value built field by field: `/`, `=`, `+` and `\` in a value are escaped, so no value
// can start another field (the values are checked by check_security_options as well).
std::string subject(const std::vector<std::pair<std::string, std::string>>& fields) {
  std::string s;
  for (const auto& [key, value] : fields) {
    s += "/" + key + "=";
    for (const char c : value) {
      if (c == '/' || c == '=' || c == '+' || c == '\\') s += '\\';
      s += c;
    }
  }
  return s;
}

std::string make_identity(const fs::path& dir, const std::string& who, const std::string& org, int days) {
  const auto key = (dir / (who + "_key.pem")).string();
  const auto csr = (dir / (who + ".csr")).string();
  const auto cert = (dir / (who + "_cert.pem")).string();
  openssl({"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", key}, "make the " + who + " key");
  openssl({"req", "-new", "-key", key, "-out", csr, "-subj", subject({{"C", "NL"}, {"O", org}, {"CN", who}})},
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

// The XML documents are built as trees and printed by tinyxml2, which escapes every text and attribute.
using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;
using tinyxml2::XMLNode;

XMLElement* add(XMLNode* parent, const char* name, const std::string& text = {}) {
  XMLElement* e = parent->GetDocument()->NewElement(name);
  if (!text.empty()) e->SetText(text.c_str());
  parent->InsertEndChild(e);
  return e;
}

// <?xml ...?>, a comment, and the root <dds>.
XMLElement* start_document(XMLDocument& doc, const std::string& comment) {
  doc.InsertEndChild(doc.NewDeclaration("xml version=\"1.0\" encoding=\"UTF-8\""));
  doc.InsertEndChild(doc.NewComment((" " + comment + " ").c_str()));
  XMLElement* dds = doc.NewElement("dds");
  doc.InsertEndChild(dds);
  return dds;
}

std::string print(const XMLDocument& doc) {
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

void schema(XMLElement* dds, const char* xsd) {
  dds->SetAttribute("xmlns:xsi", "http://www.w3.org/2001/XMLSchema-instance");
  dds->SetAttribute("xsi:noNamespaceSchemaLocation",
                    (std::string("http://www.omg.org/spec/DDS-SECURITY/20170901/") + xsd).c_str());
}

void all_domains(XMLElement* parent) {
  XMLElement* range = add(add(parent, "domains"), "id_range");
  add(range, "min", "0");
  add(range, "max", "232");
}

std::string governance_xml() {
  XMLDocument doc;
  XMLElement* dds = start_document(
      doc, "snnpilot: every participant authenticates; every topic is access-controlled and encrypted.");
  schema(dds, "omg_shared_ca_governance.xsd");
  XMLElement* rule = add(add(dds, "domain_access_rules"), "domain_rule");
  all_domains(rule);
  add(rule, "allow_unauthenticated_participants", "false");
  add(rule, "enable_join_access_control", "true");
  for (const char* k : {"discovery_protection_kind", "liveliness_protection_kind", "rtps_protection_kind"})
    add(rule, k, "ENCRYPT");
  XMLElement* topic = add(add(rule, "topic_access_rules"), "topic_rule");
  add(topic, "topic_expression", "*");
  for (const char* k : {"enable_discovery_protection", "enable_liveliness_protection",
                        "enable_read_access_control", "enable_write_access_control"})
    add(topic, k, "true");
  add(topic, "metadata_protection_kind", "ENCRYPT");
  add(topic, "data_protection_kind", "ENCRYPT");
  return print(doc);
}

void grant(XMLElement* permissions, const std::string& name, const std::string& subject,
           const std::vector<std::string>& publish) {
  XMLElement* g = add(permissions, "grant");
  g->SetAttribute("name", name.c_str());
  add(g, "subject_name", subject);
  XMLElement* validity = add(g, "validity");
  add(validity, "not_before", "2020-01-01T00:00:00");
  add(validity, "not_after", "2099-01-01T00:00:00");
  XMLElement* allow = add(g, "allow_rule");
  all_domains(allow);
  XMLElement* pub = add(add(allow, "publish"), "topics");
  for (const auto& t : publish) add(pub, "topic", t);
  add(add(add(allow, "subscribe"), "topics"), "topic", "*");
  add(g, "default", "DENY");
}

std::string permissions_xml(const std::string& ground_subject, const std::string& air_subject) {
  XMLDocument doc;
  XMLElement* dds = start_document(
      doc, "snnpilot: only ground publishes weights and setpoints; air publishes what it measures and does.");
  schema(dds, "omg_shared_ca_permissions.xsd");
  XMLElement* permissions = add(dds, "permissions");
  grant(permissions, "ground", ground_subject, ground_publish_topics());
  grant(permissions, "air", air_subject, air_publish_topics());
  return print(doc);
}

void property(XMLElement* properties, const std::string& name, const std::string& value) {
  XMLElement* p = add(properties, "property");
  add(p, "name", name);
  add(p, "value", value);
}

std::string profile(const fs::path& dir, const std::string& who, const std::vector<std::string>& peers,
                    const std::string& suffix) {
  // Fast DDS takes file://PATH (an absolute path gives three slashes).
  const auto file = [&](const std::string& f) { return "file://" + (dir / f).string(); };
  XMLDocument doc;
  XMLElement* dds = start_document(
      doc, "snnpilot " + who + " side with DDS Security on (made by `snnpilot security init`).");
  dds->SetAttribute("xmlns", "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles");
  XMLElement* profiles = add(dds, "profiles");
  if (!peers.empty()) {
    XMLElement* t = add(add(profiles, "transport_descriptors"), "transport_descriptor");
    add(t, "transport_id", "snnpilot_link");
    add(t, "type", "UDPv4");
    add(t, "sendBufferSize", "4194304");
    add(t, "receiveBufferSize", "4194304");
    XMLElement* white = add(t, "interfaceWhiteList");
    for (const auto& p : peers) add(white, "address", p);
  }
  XMLElement* participant = add(profiles, "participant");
  participant->SetAttribute("profile_name", ("snnpilot_secure_" + who + suffix).c_str());
  XMLElement* rtps = add(participant, "rtps");
  add(rtps, "name", "snnpilot_" + who);
  if (!peers.empty()) {
    // The rest of the link's set-up is config/dds_two_hosts.xml's (its comments say why): a 20 s lease
    // that rides out a short cut, 4 MB socket buffers, and the weights writer throttled.
    XMLElement* builtin = add(rtps, "builtin");
    XMLElement* discovery = add(builtin, "discovery_config");
    add(add(discovery, "leaseDuration"), "sec", "20");
    add(add(discovery, "leaseAnnouncement"), "sec", "1");
    add(add(builtin, "metatrafficUnicastLocatorList"), "locator");
    XMLElement* initial = add(builtin, "initialPeersList");
    for (const auto& p : peers) add(add(add(initial, "locator"), "udpv4"), "address", p);
    add(rtps, "sendSocketBufferSize", "4194304");
    add(rtps, "listenSocketBufferSize", "4194304");
    add(add(rtps, "userTransports"), "transport_id", "snnpilot_link");
  }
  add(rtps, "useBuiltinTransports", peers.empty() ? "true" : "false");
  XMLElement* props = add(add(rtps, "propertiesPolicy"), "properties");
  property(props, "dds.sec.auth.plugin", "builtin.PKI-DH");
  property(props, "dds.sec.auth.builtin.PKI-DH.identity_ca", file("ca_cert.pem"));
  property(props, "dds.sec.auth.builtin.PKI-DH.identity_certificate", file(who + "_cert.pem"));
  property(props, "dds.sec.auth.builtin.PKI-DH.private_key", file(who + "_key.pem"));
  property(props, "dds.sec.access.plugin", "builtin.Access-Permissions");
  property(props, "dds.sec.access.builtin.Access-Permissions.permissions_ca", file("ca_cert.pem"));
  property(props, "dds.sec.access.builtin.Access-Permissions.governance", file("governance.p7s"));
  property(props, "dds.sec.access.builtin.Access-Permissions.permissions", file("permissions.p7s"));
  property(props, "dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  if (!peers.empty()) {
    profiles->InsertEndChild(doc.NewComment(
        " the `weights` QoS profile for this link (every policy restated: an XML profile replaces the "
        "code's): reliable, TRANSIENT_LOCAL, keep last 1, asynchronous through a 128 KB / 5 ms "
        "throughput "
        "controller so a blob never starves the 500 Hz topics "));
    XMLElement* w = add(profiles, "data_writer");
    w->SetAttribute("profile_name", "snnpilot.weights");
    XMLElement* qos = add(w, "qos");
    add(add(qos, "reliability"), "kind", "RELIABLE");
    add(add(qos, "durability"), "kind", "TRANSIENT_LOCAL");
    add(add(qos, "publishMode"), "kind", "ASYNCHRONOUS");
    XMLElement* history = add(add(w, "topic"), "historyQos");
    add(history, "kind", "KEEP_LAST");
    add(history, "depth", "1");
    XMLElement* tc = add(w, "throughputController");
    add(tc, "bytesPerPeriod", "131072");
    add(tc, "periodMillisecs", "5");
  }
  return print(doc);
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
           "-sha256", "-subj", subject({{"C", "NL"}, {"O", o.organisation}, {"CN", o.organisation + " CA"}})},
          "make the CA certificate");
  SecurityFiles f;
  f.ca_cert = ca_cert;
  f.ground_subject = make_identity(dir, "ground", o.organisation, o.valid_days);
  f.air_subject = make_identity(dir, "air", o.organisation, o.valid_days);

  write(dir / "governance.xml", governance_xml());
  write(dir / "permissions.xml", permissions_xml(f.ground_subject, f.air_subject));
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
