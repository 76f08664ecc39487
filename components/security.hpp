// DDS Security with Fast DDS' builtin plugins: PKI-DH authentication, Access-Permissions
// (signed governance and permissions) and AES-GCM-GMAC encryption (SECURITY.md).
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <string>

#include "core/config.hpp"

namespace iterum::dds {

// The files a node of `role` authenticates and is authorised with, under cfg.pki_dir.
struct SecurityFiles {
  std::string ca;           // identity and permissions CA certificate
  std::string governance;   // signed governance document (domain-wide rules)
  std::string certificate;  // this node's identity certificate
  std::string private_key;
  std::string permissions;  // signed permissions document of this node
};
SecurityFiles security_files(const config::SecurityConfig& cfg, const std::string& role);

// Sets the participant properties; throws DdsError naming the first missing file.
void apply_security(eprosima::fastdds::dds::DomainParticipantQos& q, const config::SecurityConfig& cfg,
                    const std::string& role);

}  // namespace iterum::dds
