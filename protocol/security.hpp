#pragma once
// DDS Security on Tether's link (Cyclone's authentication, access-control and cryptographic
// plugins, which use OpenSSL). A SecurityOptions names the six files of one participant; a
// Participant created with it gets them as dds.sec.* QoS properties (Cyclone 0.10.2 accepts the
// security configuration per participant that way, so the plain deploy/cyclonedds.xml stays in
// force for everything else). Before creating the participant, checkSecurityFiles() verifies what
// Cyclone either does not check at start (a private key that does not match its certificate) or
// reports only as an opaque failure, and throws a SecurityError of one line naming the file.
//
// Cyclone 0.10.2 limits to know about (measured):
//   - one secure identity per process and domain: the access-control plugin keeps one local
//     permissions document, so a second secure participant in the same process and domain gets
//     the first one's permissions;
//   - a plain participant cannot be created in a domain of a process that already has a secure one
//     (and vice versa it would be refused by the peers anyway);
//   - a topic on which the local permissions allow nothing, or a writer or reader they do not
//     allow, fails to be created (DDS_RETCODE_NOT_ALLOWED_BY_SECURITY);
//   - matching precedes the exchange of the crypto keys: the first best-effort samples after a
//     match may be lost.

#include <stdexcept>
#include <string>

#include <dds/dds.h>

namespace tether {

class ConfigNode;

/// A configuration of DDS Security a user can act on: one line naming the file.
class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SecurityOptions {
  bool enabled = false;
  std::string participant;     // the participant's name: operator_station, robot_server, sim_robot
  std::string identity_ca;     // PEM, the CA that signs every identity certificate
  std::string permissions_ca;  // PEM, the CA that signs governance and permissions
  std::string certificate;     // PEM, this participant's identity
  std::string private_key;     // PEM, its key
  std::string governance;      // S/MIME signed governance document
  std::string permissions;     // S/MIME signed permissions document of this participant

  /// The layout deploy/security/make-pki.sh writes: <dir>/identity_ca.pem, permissions_ca.pem,
  /// governance.p7s and <dir>/<participant>/cert.pem, key.pem, permissions.p7s. Paths are made
  /// absolute (Cyclone resolves relative ones against the working directory).
  static SecurityOptions fromPkiDir(const std::string& dir, const std::string& participant);
};

/// From a `security:` map of a YAML configuration:
///   security: {enabled: on, pki: out/pki, participant: robot_server}
/// with optional identity_ca, permissions_ca, certificate, private_key, governance, permissions
/// overriding single files of the PKI folder (relative paths against the working directory). An
/// absent map or enabled: off gives disabled options.
SecurityOptions readSecurityOptions(const ConfigNode& security, const std::string& participant);

/// Verifies, in this order, and throws SecurityError on the first problem: every file exists and
/// parses; the CAs are within their validity; no folder of the participant's files (nor a
/// participant folder under the PKI folder) holds a CA's private key (a PEM private key whose
/// public key is a CA certificate's there, or a file named *ca*key*.pem: make-pki.sh keeps them in
/// a folder of their own); the certificate is within its validity and signed by the
/// identity CA; the private key matches the certificate; governance and permissions are signed by
/// the permissions CA and unaltered since; the permissions grant the certificate's subject name and
/// that grant is valid now.
void checkSecurityFiles(const SecurityOptions& options);

/// "file:/abs/path" as Cyclone wants it.
std::string securityUri(const std::string& path);

/// Adds the dds.sec.* properties (plugins by their plain names, files as file: URIs) to qos.
void addSecurityQos(dds_qos_t* qos, const SecurityOptions& options);

/// deploy/cyclonedds-secure.xml (source tree, then the installed copy); "" when neither exists.
std::string defaultSecureDdsConfigPath();

/// A Cyclone configuration string for tools that read security from XML (ddsperf, or
/// dds_create_domain): the template's ${TETHER_IDENTITY_CA}, ${TETHER_CERTIFICATE},
/// ${TETHER_PRIVATE_KEY}, ${TETHER_PERMISSIONS_CA}, ${TETHER_GOVERNANCE}, ${TETHER_PERMISSIONS}
/// replaced by file: URIs. Throws SecurityError naming the template when it cannot be read or a
/// placeholder is missing.
std::string secureDdsConfig(const SecurityOptions& options, const std::string& template_path);

/// The subject of a PEM certificate as RFC 2253 ("CN=robot_server,O=Tether,C=DE"), the form the
/// permissions' <subject_name> must use. Throws SecurityError naming the file.
std::string certificateSubject(const std::string& certificate_path);

}  // namespace tether
