#pragma once
// The PKI of the security tests: deploy/security/make-pki.sh run into a fresh temporary folder,
// removed again by the destructor.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace tether::test {

class TempPki {
 public:
  explicit TempPki(const std::string& operators = "operator_station operator_station_2") {
    char pattern[] = "/tmp/tether_pki_XXXXXX";
    if (mkdtemp(pattern) == nullptr) throw std::runtime_error("mkdtemp failed");
    dir_ = pattern;
    const std::string cmd = "bash " TETHER_SOURCE_DIR
                            "/deploy/security/make-pki.sh --quiet --out '" +
                            dir_ + "' --operators '" + operators + "'";
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("failed: " + cmd);
  }
  ~TempPki() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  TempPki(const TempPki&) = delete;
  TempPki& operator=(const TempPki&) = delete;

  const std::string& dir() const { return dir_; }
  std::string path(const std::string& relative) const { return dir_ + "/" + relative; }

 private:
  std::string dir_;
};

inline std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void writeFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
}

/// Replaces the first occurrence of `from`; throws when there is none.
inline void replaceInFile(const std::string& path, const std::string& from, const std::string& to) {
  std::string text = readFile(path);
  const std::size_t pos = text.find(from);
  if (pos == std::string::npos) throw std::runtime_error("'" + from + "' not in " + path);
  text.replace(pos, from.size(), to);
  writeFile(path, text);
}

}  // namespace tether::test
