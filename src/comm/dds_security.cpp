#include "cotrans/comm/dds_security.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#ifndef COTRANS_DDS_SECURITY_PLUGIN_DIR
#define COTRANS_DDS_SECURITY_PLUGIN_DIR ""
#endif

namespace cotrans {

namespace {

namespace fs = std::filesystem;

std::string readHead(const fs::path& p, const std::string& what) {
  std::error_code ec;
  if (!fs::exists(p, ec))
    throw std::invalid_argument("--security: " + what + " " + p.string() + ": no such file");
  if (!fs::is_regular_file(p, ec))
    throw std::invalid_argument("--security: " + what + " " + p.string() + ": not a file");
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::invalid_argument("--security: " + what + " " + p.string() + ": unreadable");
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (head.empty())
    throw std::invalid_argument("--security: " + what + " " + p.string() + ": empty");
  return head;
}

// the file exists and starts like its kind; Cyclone's plugins check the rest (signatures,
// chains, validity) when the participant is created
std::string checked(const fs::path& p, const std::string& what, const std::string& marker) {
  const std::string head = readHead(p, what);
  if (head.find(marker) == std::string::npos)
    throw std::invalid_argument("--security: " + what + " " + p.string() + ": no '" + marker +
                                "' in it (not a " + what + ")");
  return fs::absolute(p).lexically_normal().string();
}

}  // namespace

std::string plantEnclave() {
  return "cotrans/plant";
}

std::string agentEnclave(int id) {
  return "cotrans/agent_" + std::to_string(id + 1);
}

DdsSecurity ddsSecurityFromKeystore(const std::string& keystore, const std::string& enclave) {
  std::error_code ec;
  if (keystore.empty()) throw std::invalid_argument("--security: a keystore directory expected");
  if (!fs::is_directory(keystore, ec))
    throw std::invalid_argument("--security: keystore " + keystore +
                                ": not a directory (make one with scripts/make-dds-security.sh)");
  const fs::path dir = fs::path(keystore) / "enclaves" / enclave;
  if (!fs::is_directory(dir, ec))
    throw std::invalid_argument("--security: enclave " + dir.string() +
                                ": no such directory in the keystore");
  const std::string pem_cert = "-----BEGIN CERTIFICATE-----";
  const std::string smime = "MIME-Version";
  DdsSecurity s;
  s.enclave = dir.string();
  s.identity_ca = checked(dir / "identity_ca.cert.pem", "identity CA certificate", pem_cert);
  s.identity_certificate = checked(dir / "cert.pem", "identity certificate", pem_cert);
  s.private_key = checked(dir / "key.pem", "private key", "PRIVATE KEY-----");
  s.permissions_ca =
      checked(dir / "permissions_ca.cert.pem", "permissions CA certificate", pem_cert);
  s.governance = checked(dir / "governance.p7s", "signed governance document", smime);
  s.permissions = checked(dir / "permissions.p7s", "signed permissions document", smime);
  return s;
}

std::vector<std::pair<std::string, std::string>> ddsSecurityProperties(const DdsSecurity& s) {
  const std::string dir = COTRANS_DDS_SECURITY_PLUGIN_DIR;
  auto plugin = [&](const std::string& name) {
    if (dir.empty()) return name;  // Cyclone's own search (dlopen of lib<name>.so)
    const fs::path p = fs::path(dir) / ("lib" + name + ".so");
    std::error_code ec;
    if (!fs::exists(p, ec))
      throw std::runtime_error("DDS Security: plugin " + p.string() +
                               " is not installed (apt-get install libddsc0debian)");
    return p.string();
  };
  auto file = [](const std::string& p) { return "file:" + p; };
  return {
      {"dds.sec.auth.library.path", plugin("dds_security_auth")},
      {"dds.sec.auth.library.init", "init_authentication"},
      {"dds.sec.auth.library.finalize", "finalize_authentication"},
      {"dds.sec.auth.identity_ca", file(s.identity_ca)},
      {"dds.sec.auth.identity_certificate", file(s.identity_certificate)},
      {"dds.sec.auth.private_key", file(s.private_key)},
      {"dds.sec.access.library.path", plugin("dds_security_ac")},
      {"dds.sec.access.library.init", "init_access_control"},
      {"dds.sec.access.library.finalize", "finalize_access_control"},
      {"dds.sec.access.permissions_ca", file(s.permissions_ca)},
      {"dds.sec.access.governance", file(s.governance)},
      {"dds.sec.access.permissions", file(s.permissions)},
      {"dds.sec.crypto.library.path", plugin("dds_security_crypto")},
      {"dds.sec.crypto.library.init", "init_crypto"},
      {"dds.sec.crypto.library.finalize", "finalize_crypto"},
  };
}

}  // namespace cotrans
