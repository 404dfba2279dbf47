// The checks of a participant's DDS Security files before Cyclone gets them: each problem a user
// can make gives one line naming the file. The PKI is made by deploy/security/make-pki.sh.
#include <gtest/gtest.h>

#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "common/config.hpp"
#include "protocol/security.hpp"
#include "protocol/security_cli.hpp"
#include "protocol/streams.hpp"
#include "test/protocol/pki_util.hpp"

namespace tether {
namespace {

/// The message checkSecurityFiles throws ("" when it accepts the files).
std::string problem(const SecurityOptions& o) {
  try {
    checkSecurityFiles(o);
  } catch (const SecurityError& e) {
    return e.what();
  }
  return "";
}

void expectOneLineNaming(const std::string& message, const std::string& file,
                         const std::string& words) {
  EXPECT_NE(message.find(file), std::string::npos) << message;
  EXPECT_NE(message.find(words), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_EQ(message.rfind("security: ", 0), 0u) << message;
}

TEST(SecurityFiles, MakePkiOutputIsAcceptedAndIdempotent) {
  test::TempPki pki;
  for (const char* name : {"operator_station", "operator_station_2", "robot_server", "sim_robot"}) {
    const SecurityOptions o = SecurityOptions::fromPkiDir(pki.dir(), name);
    EXPECT_EQ(problem(o), "") << name;
    EXPECT_EQ(certificateSubject(o.certificate), std::string("CN=") + name + ",O=Tether,C=DE");
    EXPECT_EQ(o.permissions, pki.dir() + "/" + name + "/permissions.p7s");
  }
  // A second run keeps every file (same CA, same signatures) and the result still verifies.
  const std::string ca = test::readFile(pki.path("identity_ca.pem"));
  const std::string signed_permissions = test::readFile(pki.path("robot_server/permissions.p7s"));
  const std::string cmd = "bash " TETHER_SOURCE_DIR "/deploy/security/make-pki.sh --quiet --out '" +
                          pki.dir() + "' --operators 'operator_station operator_station_2'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(test::readFile(pki.path("identity_ca.pem")), ca);
  EXPECT_EQ(test::readFile(pki.path("robot_server/permissions.p7s")), signed_permissions);
  EXPECT_EQ(problem(SecurityOptions::fromPkiDir(pki.dir(), "robot_server")), "");
  // What each may do: the operator publishes targets and subscribes wrench and status only.
  const std::string op = test::readFile(pki.path("operator_station/permissions.xml"));
  const std::size_t pub = op.find("<publish>"), sub = op.find("<subscribe>");
  ASSERT_NE(pub, std::string::npos);
  ASSERT_NE(sub, std::string::npos);
  // The stream names are the code's (the wire version in target's and wrench's).
  EXPECT_LT(op.find(std::string("<topic>tether/*/") + streamName(Stream::kTarget) + "</topic>"),
            sub);
  EXPECT_GT(op.find(std::string("<topic>tether/*/") + streamName(Stream::kWrench) + "</topic>"),
            sub);
  EXPECT_EQ(op.find("tether/*/target<"), std::string::npos);
  EXPECT_GT(op.find("tether/*/status"), sub);
  EXPECT_EQ(op.find("tether/*/command"), std::string::npos);
  EXPECT_EQ(op.find("tether/*/state"), std::string::npos);
}

TEST(SecurityFiles, MissingCertificateIsNamed) {
  test::TempPki pki("operator_station");
  SecurityOptions o = SecurityOptions::fromPkiDir(pki.dir(), "operator_station");
  std::filesystem::remove(o.certificate);
  expectOneLineNaming(problem(o), o.certificate, "not found");
  // A participant the PKI has no folder for: the same, naming where it looked.
  const SecurityOptions nobody = SecurityOptions::fromPkiDir(pki.dir(), "operator_station_9");
  expectOneLineNaming(problem(nobody), pki.dir() + "/operator_station_9/cert.pem", "not found");
}

TEST(SecurityFiles, ExpiredCertificateIsNamed) {
  test::TempPki pki("operator_station");
  SecurityOptions o = SecurityOptions::fromPkiDir(pki.dir(), "operator_station");
  // Re-issue the operator's certificate by the same CA with a validity that ended yesterday.
  auto read_cert = [](const std::string& path) {
    FILE* f = std::fopen(path.c_str(), "r");
    X509* c = PEM_read_X509(f, nullptr, nullptr, nullptr);
    std::fclose(f);
    return c;
  };
  auto read_key = [](const std::string& path) {
    FILE* f = std::fopen(path.c_str(), "r");
    EVP_PKEY* k = PEM_read_PrivateKey(f, nullptr, nullptr, nullptr);
    std::fclose(f);
    return k;
  };
  X509* ca = read_cert(pki.path("identity_ca.pem"));
  EVP_PKEY* ca_key = read_key(pki.path("identity_ca_key.pem"));
  X509* old = read_cert(o.certificate);
  EVP_PKEY* key = read_key(o.private_key);
  ASSERT_TRUE(ca && ca_key && old && key);
  X509* cert = X509_new();
  X509_set_version(cert, 2);
  ASN1_INTEGER_set(X509_get_serialNumber(cert), 4242);
  X509_set_subject_name(cert, X509_get_subject_name(old));
  X509_set_issuer_name(cert, X509_get_subject_name(ca));
  X509_gmtime_adj(X509_getm_notBefore(cert), -2 * 86400);
  X509_gmtime_adj(X509_getm_notAfter(cert), -86400);
  X509_set_pubkey(cert, key);
  ASSERT_GT(X509_sign(cert, ca_key, EVP_sha256()), 0);
  const std::string expired = pki.path("operator_station/expired.pem");
  FILE* f = std::fopen(expired.c_str(), "w");
  PEM_write_X509(f, cert);
  std::fclose(f);
  X509_free(cert);
  X509_free(old);
  X509_free(ca);
  EVP_PKEY_free(key);
  EVP_PKEY_free(ca_key);

  o.certificate = expired;
  expectOneLineNaming(problem(o), expired, "expired on");
}

TEST(SecurityFiles, PermissionsSignedByAnotherCaAreNamed) {
  test::TempPki pki("operator_station");
  test::TempPki other("operator_station");  // a second PKI: its own permissions CA
  SecurityOptions o = SecurityOptions::fromPkiDir(pki.dir(), "operator_station");
  o.permissions = other.path("operator_station/permissions.p7s");
  // Its subject is the same, so only the signature can tell.
  const std::string message = problem(o);
  expectOneLineNaming(message, o.permissions, "not by the permissions CA");
  EXPECT_NE(message.find(o.permissions_ca), std::string::npos) << message;
  // The same for the governance.
  o = SecurityOptions::fromPkiDir(pki.dir(), "operator_station");
  o.governance = other.path("governance.p7s");
  expectOneLineNaming(problem(o), o.governance, "not by the permissions CA");
}

TEST(SecurityFiles, ParticipantNotListedInPermissionsIsNamed) {
  test::TempPki pki("operator_station");
  // robot_server's identity with the operator's permissions document (validly signed).
  SecurityOptions o = SecurityOptions::fromPkiDir(pki.dir(), "robot_server");
  o.permissions = pki.path("operator_station/permissions.p7s");
  const std::string message = problem(o);
  expectOneLineNaming(message, o.permissions, "do not list participant 'robot_server'");
  EXPECT_NE(message.find("CN=robot_server,O=Tether,C=DE"), std::string::npos) << message;
}

TEST(SecurityFiles, PrivateKeyNotMatchingTheCertificateIsNamed) {
  test::TempPki pki("operator_station");
  SecurityOptions o = SecurityOptions::fromPkiDir(pki.dir(), "operator_station");
  o.private_key = pki.path("robot_server/key.pem");
  const std::string message = problem(o);
  expectOneLineNaming(message, o.private_key, "does not match certificate");
  EXPECT_NE(message.find(o.certificate), std::string::npos) << message;
}

TEST(SecurityFiles, TamperedPermissionsAreNamed) {
  test::TempPki pki("operator_station");
  SecurityOptions o = SecurityOptions::fromPkiDir(pki.dir(), "operator_station");
  // The operator grants itself the joint commands inside the signed text.
  test::replaceInFile(o.permissions, "<topic>tether/*/control_request</topic>",
                      "<topic>tether/*/command</topic>");
  expectOneLineNaming(problem(o), o.permissions, "does not verify");
  // A permissions grant whose validity has ended: re-signed by the right CA, refused by date.
  test::TempPki fresh("operator_station");
  SecurityOptions d = SecurityOptions::fromPkiDir(fresh.dir(), "operator_station");
  const std::string xml = fresh.path("operator_station/permissions.xml");
  std::string text = test::readFile(xml);
  const std::size_t a = text.find("<not_after>");
  const std::size_t b = text.find("</not_after>");
  text.replace(a, b - a, "<not_after>2020-01-01T00:00:00");
  test::writeFile(xml, text);
  const std::string sign = "openssl smime -sign -text -in '" + xml + "' -out '" + d.permissions +
                           "' -signer '" + d.permissions_ca + "' -inkey '" +
                           fresh.path("permissions_ca_key.pem") + "'";
  ASSERT_EQ(std::system(sign.c_str()), 0);
  expectOneLineNaming(problem(d), d.permissions, "expired on 2020-01-01T00:00:00");
}

TEST(SecurityFiles, SecureConfigTemplateIsFilledWithFileUris) {
  test::TempPki pki("operator_station");
  const SecurityOptions o = SecurityOptions::fromPkiDir(pki.dir(), "operator_station");
  const std::string path = defaultSecureDdsConfigPath();
  ASSERT_FALSE(path.empty());
  const std::string xml = secureDdsConfig(o, path);
  EXPECT_EQ(xml.find("${"), std::string::npos);
  EXPECT_NE(xml.find("<IdentityCertificate>file:" + o.certificate + "</IdentityCertificate>"),
            std::string::npos);
  EXPECT_NE(xml.find("<Permissions>file:" + o.permissions + "</Permissions>"), std::string::npos);
  EXPECT_NE(xml.find("<PermissionsCA>file:" + o.permissions_ca + "</PermissionsCA>"),
            std::string::npos);
  EXPECT_EQ(securityUri("rel/x.pem"),
            "file:" + std::filesystem::current_path().string() + "/rel/x.pem");
  // A template without a placeholder is an error naming it.
  const std::string bad = pki.path("bad.xml");
  test::writeFile(bad, "<CycloneDDS/>");
  try {
    secureDdsConfig(o, bad);
    ADD_FAILURE() << "accepted a template without placeholders";
  } catch (const SecurityError& e) {
    expectOneLineNaming(e.what(), bad, "${TETHER_IDENTITY_CA}");
  }
}

TEST(SecurityFiles, OptionsFromConfigAndCommandLine) {
  test::TempPki pki("operator_station");
  // YAML: off by default, a PKI folder plus a participant name, one file overridden.
  {
    ConfigFile file = ConfigFile::fromString("security: {enabled: off, pki: x}\n", "op.yaml");
    EXPECT_FALSE(readSecurityOptions(file.root().childOr("security"), "operator_station").enabled);
    EXPECT_NO_THROW(file.finish());
  }
  {
    ConfigFile file = ConfigFile::fromString(
        "security:\n  enabled: on\n  pki: " + pki.dir() +
            "\n  participant: robot_server\n  governance: " + pki.path("gov.p7s") + "\n",
        "robot.yaml");
    const SecurityOptions o = readSecurityOptions(file.root().childOr("security"), "robot_server");
    EXPECT_NO_THROW(file.finish());
    EXPECT_TRUE(o.enabled);
    EXPECT_EQ(o.certificate, pki.path("robot_server/cert.pem"));
    EXPECT_EQ(o.governance, pki.path("gov.p7s"));
    EXPECT_EQ(o.identity_ca, pki.path("identity_ca.pem"));
  }
  {
    ConfigFile file = ConfigFile::fromString("security: {enabled: on}\n", "robot.yaml");
    try {
      readSecurityOptions(file.root().childOr("security"), "robot_server");
      ADD_FAILURE() << "accepted security without files";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("robot.yaml: security.identity_ca"), std::string::npos)
          << e.what();
    }
  }
  // Command line: --secure --pki DIR [--participant NAME].
  CLI::App app;
  SecurityCli cli;
  addSecurityOptions(app, cli);
  const std::string dir = pki.dir();
  const char* argv[] = {"x", "--secure", "--pki", dir.c_str()};
  app.parse(4, const_cast<char**>(argv));
  const SecurityOptions o = cli.options("operator_station");
  EXPECT_TRUE(o.enabled);
  EXPECT_EQ(o.private_key, pki.path("operator_station/key.pem"));
  EXPECT_EQ(problem(o), "");
  SecurityCli off;
  EXPECT_FALSE(off.options("operator_station").enabled);
}

}  // namespace
}  // namespace tether
