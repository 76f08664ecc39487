#include "components/security.hpp"

#include <filesystem>

#include "components/dds.hpp"

namespace iterum::dds {

SecurityFiles security_files(const config::SecurityConfig& cfg, const std::string& role) {
  const std::filesystem::path dir(cfg.pki_dir);
  return {(dir / "ca.pem").string(), (dir / "governance.p7s").string(), (dir / role / "cert.pem").string(),
          (dir / role / "key.pem").string(), (dir / role / "permissions.p7s").string()};
}

void apply_security(eprosima::fastdds::dds::DomainParticipantQos& q, const config::SecurityConfig& cfg,
                    const std::string& role) {
  const SecurityFiles f = security_files(cfg, role);
  for (const auto* p : {&f.ca, &f.governance, &f.certificate, &f.private_key, &f.permissions}) {
    if (!std::filesystem::is_regular_file(*p)) {
      throw DdsError("DDS Security for the " + role + ": missing " + *p + " (scripts/make-demo-pki creates a demo set)");
    }
  }
  auto& props = q.properties().properties();
  auto set = [&](const std::string& k, const std::string& v) { props.emplace_back(k, v); };
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", "file://" + f.ca);
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", "file://" + f.certificate);
  set("dds.sec.auth.builtin.PKI-DH.private_key", "file://" + f.private_key);
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", "file://" + f.ca);
  set("dds.sec.access.builtin.Access-Permissions.governance", "file://" + f.governance);
  set("dds.sec.access.builtin.Access-Permissions.permissions", "file://" + f.permissions);
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace iterum::dds
