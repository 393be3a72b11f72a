// snnpilot security init: CA, identities, signed governance and permissions, secure Fast DDS profiles.
#include <iostream>

#include "cli.hpp"
#include "snnpilot/framework/security.hpp"

using namespace snnpilot;

SNNPILOT_CLI_COMMANDS(70, "security", [](CLI::App& root) {
  auto* sec = root.add_subcommand("security", "DDS Security for the ground/air link");
  sec->require_subcommand(1);
  auto o = std::make_shared<framework::SecurityInitOptions>();
  auto* init =
      sec->add_subcommand("init",
                          "Create a CA, ground and air identities, signed governance/permissions (only "
                          "ground may publish weights and "
                          "setpoints) and the Fast DDS profiles dds_secure_ground.xml / dds_secure_air.xml");
  init->add_option("--out", o->out_dir, "output folder (keep ca_key.pem off the drone)")->required();
  init->add_option("--org", o->organisation,
                   "organisation in the certificate subjects (letters, digits, spaces, . _ -; 1-64)");
  init->add_flag("--force", o->force,
                 "replace a set-up already in --out (a new CA: what the old one signed no longer verifies)");
  init->add_option("--days", o->valid_days, "certificate validity in days")->check(CLI::Range(1, 36500));
  init->add_option(
          "--peers", o->peers,
          "two-host link: the addresses of both hosts (IPv4 or host names; UDP unicast, initial peers)")
      ->delimiter(',');
  init->callback([o] {
    const auto f = framework::security_init(*o);
    std::cout << "security: CA            " << f.ca_cert << "\n"
              << "security: ground        " << f.ground_subject << "  -> " << f.ground_profile << "\n"
              << "security: air           " << f.air_subject << "  -> " << f.air_profile << "\n"
              << "security: governance    " << f.governance
              << " (authentication, access control, encryption)\n"
              << "security: permissions   " << f.permissions << "\n"
              << "Run the ground side with --dds " << f.ground_profile << " and the air side with --dds "
              << f.air_profile << ".\n";
  });
});
