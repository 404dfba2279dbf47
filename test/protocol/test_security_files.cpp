// The checks of a participant's DDS Security files before Cyclone gets them: each problem a user
// can make gives one line naming the file. The PKI is made by deploy/security/make-pki.sh.
#include <gtest/gtest.h>

#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>

#include "common/config.hpp"
#include "protocol/security.hpp"
#include "protocol/security_cli.hpp"
#include "protocol/streams.hpp"
#include "test/protocol/pki_util.hpp"
#include "tether_source_paths.hpp"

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
  const std::string cmd = pki.command("--quiet --operators 'operator_station operator_station_2'");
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

/// A shell command's exit status and its stdout and stderr together.
std::pair<int, std::string> shell(const std::string& cmd) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return {-1, ""};
  char buf[512];
  while (std::fgets(buf, sizeof(buf), p) != nullptr) out += buf;
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

EVP_PKEY* readKeyOrNull(const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "r");
  if (f == nullptr) return nullptr;
  EVP_PKEY* k = PEM_read_PrivateKey(
      f, nullptr, [](char*, int, int, void*) { return -1; }, nullptr);
  std::fclose(f);
  return k;
}

/// Whether the private key in key_path is that of the certificate in cert_path.
bool keyOf(const std::string& key_path, const std::string& cert_path) {
  EVP_PKEY* key = readKeyOrNull(key_path);
  FILE* f = std::fopen(cert_path.c_str(), "r");
  X509* cert = f != nullptr ? PEM_read_X509(f, nullptr, nullptr, nullptr) : nullptr;
  if (f != nullptr) std::fclose(f);
  const bool same =
      key != nullptr && cert != nullptr && EVP_PKEY_eq(key, X509_get0_pubkey(cert)) == 1;
  EVP_PKEY_free(key);
  X509_free(cert);
  return same;
}

TEST(SecurityFiles, MakePkiKeepsTheCaKeysOutOfTheParticipantsFolder) {
  test::TempPki pki;
  // Every private key under the participants' folder, found by content, is a participant's.
  int keys = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(pki.dir())) {
    if (!e.is_regular_file()) continue;
    const std::string f = e.path().string();
    EXPECT_FALSE(keyOf(f, pki.path("identity_ca.pem"))) << f;
    EXPECT_FALSE(keyOf(f, pki.path("permissions_ca.pem"))) << f;
    EXPECT_EQ(e.path().filename().string().find("ca_key"), std::string::npos) << f;
    if (EVP_PKEY* k = readKeyOrNull(f)) {
      ++keys;
      EXPECT_EQ(e.path().filename(), "key.pem") << f;
      EXPECT_TRUE(keyOf(f, e.path().parent_path().string() + "/cert.pem")) << f;
      EVP_PKEY_free(k);
    }
  }
  EXPECT_EQ(keys, 6);  // two operators, the safety officer, robot_server, sim_robot, the bridge
  // The CA keys are beside it, private to the owner, and are the CA certificates' keys.
  EXPECT_EQ(std::filesystem::path(pki.caDir()).parent_path(),
            std::filesystem::path(pki.dir()).parent_path());
  EXPECT_TRUE(keyOf(pki.caPath("identity_ca_key.pem"), pki.path("identity_ca.pem")));
  EXPECT_TRUE(keyOf(pki.caPath("permissions_ca_key.pem"), pki.path("permissions_ca.pem")));
  const auto perms = std::filesystem::status(pki.caDir()).permissions();
  EXPECT_EQ(perms & (std::filesystem::perms::group_all | std::filesystem::perms::others_all),
            std::filesystem::perms::none);
  // Not quiet, the script says where the keys are and that they stay off the robot.
  const auto [code, out] = shell(pki.command(""));
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("WARNING: the CA private keys are in " + pki.caDir() +
                     ": keep that folder off the robot"),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find("wrote"), std::string::npos) << "a second run keeps every file: " << out;
  // A CA folder inside the participants' folder is refused.
  const auto [inside, why] =
      shell("bash " TETHER_SOURCE_DIR "/deploy/security/make-pki.sh --out '" + pki.dir() +
            "' --ca-dir '" + pki.path("ca") + "' --quiet");
  EXPECT_EQ(inside, 2);
  EXPECT_NE(why.find("is inside " + pki.dir()), std::string::npos) << why;
  EXPECT_FALSE(std::filesystem::exists(pki.path("ca")));
}

TEST(SecurityFiles, AnOldLayoutWithTheCaKeysInsideIsMigrated) {
  test::TempPki pki("operator_station");
  const std::string signed_permissions = test::readFile(pki.path("robot_server/permissions.p7s"));
  // The layout before the CA keys moved out: the keys next to the participants' files.
  for (const char* name : {"identity_ca_key.pem", "permissions_ca_key.pem"}) {
    std::filesystem::rename(pki.caPath(name), pki.path(name));
  }
  EXPECT_NE(problem(SecurityOptions::fromPkiDir(pki.dir(), "robot_server")), "");
  const auto [code, out] = shell(pki.command("--quiet --operators operator_station"));
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("moved " + pki.path("identity_ca_key.pem") + " to " +
                     pki.caPath("identity_ca_key.pem")),
            std::string::npos)
      << out;
  EXPECT_FALSE(std::filesystem::exists(pki.path("identity_ca_key.pem")));
  EXPECT_FALSE(std::filesystem::exists(pki.path("permissions_ca_key.pem")));
  EXPECT_TRUE(keyOf(pki.caPath("identity_ca_key.pem"), pki.path("identity_ca.pem")));
  EXPECT_EQ(test::readFile(pki.path("robot_server/permissions.p7s")), signed_permissions);
  EXPECT_EQ(problem(SecurityOptions::fromPkiDir(pki.dir(), "robot_server")), "");
  // Two different keys for one CA: refused, nothing overwritten.
  test::TempPki other("operator_station");
  std::filesystem::copy_file(other.caPath("identity_ca_key.pem"), pki.path("identity_ca_key.pem"));
  const auto [refused, why] = shell(pki.command("--quiet --operators operator_station"));
  EXPECT_EQ(refused, 2);
  EXPECT_NE(why.find("two different CA keys"), std::string::npos) << why;
  EXPECT_TRUE(keyOf(pki.caPath("identity_ca_key.pem"), pki.path("identity_ca.pem")));
  // A CA certificate whose key is nowhere: refused rather than a new CA that breaks every identity.
  std::filesystem::remove(pki.path("identity_ca_key.pem"));
  const auto [lost, lost_why] =
      shell("bash " TETHER_SOURCE_DIR "/deploy/security/make-pki.sh --quiet --out '" + pki.dir() +
            "' --ca-dir '" + other.dir() + "-elsewhere'");
  std::filesystem::remove_all(other.dir() + "-elsewhere");
  EXPECT_EQ(lost, 2);
  EXPECT_NE(lost_why.find(pki.path("identity_ca.pem") + " exists but its key is not in"),
            std::string::npos)
      << lost_why;
}

TEST(SecurityFiles, ACaKeyInTheParticipantsFolderIsRefusedNamingIt) {
  test::TempPki pki("operator_station");
  const SecurityOptions o = SecurityOptions::fromPkiDir(pki.dir(), "operator_station");
  // By the key material, whatever its name: in the participant's own folder ...
  const std::string hidden = pki.path("operator_station/backup.pem");
  std::filesystem::copy_file(pki.caPath("identity_ca_key.pem"), hidden);
  expectOneLineNaming(problem(o), hidden, "is the key of the identity CA " + o.identity_ca);
  std::filesystem::remove(hidden);
  // ... in another participant's folder of the same PKI, or at its top.
  const std::string other = pki.path("robot_server/k.pem");
  std::filesystem::copy_file(pki.caPath("permissions_ca_key.pem"), other);
  expectOneLineNaming(problem(o), other, "is the key of the permissions CA " + o.permissions_ca);
  std::filesystem::remove(other);
  const std::string top = pki.path("permissions_ca_key.pem");
  std::filesystem::copy_file(pki.caPath("permissions_ca_key.pem"), top);
  const std::string message = problem(o);
  expectOneLineNaming(message, top, "must not be on a participant's computer");
  EXPECT_NE(message.find("-ca-private"), std::string::npos) << message;
  std::filesystem::remove(top);
  // The key of another CA whose certificate lies there too.
  test::TempPki rogue("operator_station");
  std::filesystem::copy_file(rogue.path("identity_ca.pem"), pki.path("operator_station/old.pem"));
  std::filesystem::copy_file(rogue.caPath("identity_ca_key.pem"), pki.path("operator_station/x"));
  expectOneLineNaming(problem(o), pki.path("operator_station/x"),
                      "is the key of the CA " + pki.path("operator_station/old.pem"));
  std::filesystem::remove(pki.path("operator_station/x"));
  EXPECT_EQ(problem(o), "");  // a CA certificate alone is public
  // By the name, when the key cannot be compared (encrypted, or no certificate of it there).
  const std::string named = pki.path("operator_station/site_ca_key.pem");
  std::filesystem::copy_file(pki.path("robot_server/key.pem"), named);
  expectOneLineNaming(problem(o), named, "named like a CA private key (*ca*key*.pem)");
  std::filesystem::remove(named);
  EXPECT_EQ(problem(o), "");
}

TEST(SecurityFiles, EstopPermissionsSayWhoMayStop) {
  // Each participant's published and subscribed streams, as make-pki.sh grants them.
  auto lists = [](const std::string& xml_path) {
    const std::string xml = test::readFile(xml_path);
    std::string pub, sub;
    auto section = [&](const std::string& tag) {
      const std::size_t a = xml.find("<" + tag + ">"), b = xml.find("</" + tag + ">");
      std::string names;
      if (a == std::string::npos || b == std::string::npos) return names;
      for (std::size_t p = xml.find("tether/*/", a); p < b; p = xml.find("tether/*/", p + 1)) {
        const std::size_t end = xml.find('<', p);
        names += (names.empty() ? "" : " ") + xml.substr(p + 9, end - p - 9);
      }
      return names;
    };
    return std::make_pair(section("publish"), section("subscribe"));
  };
  {
    test::TempPki pki("operator_station");
    using P = std::pair<std::string, std::string>;
    EXPECT_EQ(lists(pki.path("operator_station/permissions.xml")),
              P("target_v4 control_request operator_rendered estop", "wrench_v4 status control"));
    EXPECT_EQ(lists(pki.path("safety_officer/permissions.xml")), P("estop", "status control"));
    EXPECT_EQ(lists(pki.path("robot_server/permissions.xml")),
              P("wrench_v4 status control command observed",
                "target_v4 control_request estop state joints"));
    EXPECT_EQ(lists(pki.path("sim_robot/permissions.xml")), P("state joints", "command"));
    EXPECT_EQ(problem(SecurityOptions::fromPkiDir(pki.dir(), "safety_officer")), "");
  }
  {
    test::TempPki pki("operator_station", "--estop-by safety_officers");
    EXPECT_EQ(lists(pki.path("operator_station/permissions.xml")).first,
              "target_v4 control_request operator_rendered");
    EXPECT_EQ(lists(pki.path("safety_officer/permissions.xml")).first, "estop");
  }
  {
    test::TempPki pki("operator_station",
                      "--estop-by none --safety-officers 'officer_a officer_b'");
    EXPECT_EQ(lists(pki.path("operator_station/permissions.xml")).first,
              "target_v4 control_request operator_rendered");
    const std::string officer = test::readFile(pki.path("officer_b/permissions.xml"));
    EXPECT_EQ(officer.find("<publish>"), std::string::npos) << officer;
    EXPECT_EQ(problem(SecurityOptions::fromPkiDir(pki.dir(), "officer_b")), "");
  }
  const auto [code, out] = shell("bash " TETHER_SOURCE_DIR
                                 "/deploy/security/make-pki.sh --out /nonexistent --estop-by all");
  EXPECT_EQ(code, 2);
  EXPECT_NE(out.find("--estop-by: unknown role 'all'"), std::string::npos) << out;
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
  EVP_PKEY* ca_key = read_key(pki.caPath("identity_ca_key.pem"));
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
                           fresh.caPath("permissions_ca_key.pem") + "'";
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
