// DDS Security for the transport (OMG DDS Security 1.1 through Cyclone DDS's builtin
// authentication, access control and cryptography plugins, libddsc0debian): the files of one
// participant's identity, read from an SROS2-style keystore (scripts/make-dds-security.sh;
// docs/transport.md, "Secure mode").
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace cotrans {

/// One participant's security files (absolute paths); all empty: security off.
struct DdsSecurity {
  std::string enclave;               ///< the keystore directory the files came from (messages)
  std::string identity_ca;           ///< identity_ca.cert.pem: the CA every peer's cert chains to
  std::string identity_certificate;  ///< cert.pem: this participant's identity
  std::string private_key;           ///< key.pem: its private key (unencrypted PEM)
  std::string permissions_ca;        ///< permissions_ca.cert.pem: signer of the two documents
  std::string governance;            ///< governance.p7s: domain and topic protection rules
  std::string permissions;           ///< permissions.p7s: what this identity may publish/read
  bool enabled() const { return !identity_certificate.empty(); }
};

/// The files of enclave `enclave` (e.g. "cotrans/plant") of the SROS2 keystore `keystore`
/// (KEYSTORE/enclaves/ENCLAVE/{identity_ca.cert.pem, cert.pem, key.pem, permissions_ca.cert.pem,
/// governance.p7s, permissions.p7s}). Throws std::invalid_argument naming the first file that
/// is missing, unreadable, empty or not of its kind (PEM certificate, PEM private key, S/MIME).
DdsSecurity ddsSecurityFromKeystore(const std::string& keystore, const std::string& enclave);

/// The enclave a team process uses: "cotrans/plant", "cotrans/agent_<id + 1>".
std::string plantEnclave();
std::string agentEnclave(int id);

/// The participant QoS properties ("dds.sec.*" name, value) that enable `s`: the three plugin
/// libraries of Cyclone DDS and the six files as file: URIs. Throws std::runtime_error when
/// the plugins are not installed.
std::vector<std::pair<std::string, std::string>> ddsSecurityProperties(const DdsSecurity& s);

}  // namespace cotrans
