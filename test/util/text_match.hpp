#pragma once
// Regular-expression search in a test's text (XML, logs) through POSIX <regex.h>, extended syntax
// (no \d: write [0-9]; a newline is a newline character in the pattern). Not std::regex: GCC 12 at
// -O3 with AddressSanitizer reports -Wmaybe-uninitialized inside libstdc++'s std::regex
// (std::function's _M_invoker), a false positive that -Werror turns into a failed sanitizer build.

#include <regex.h>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace tether::test {

/// The first group of every match of pattern (POSIX extended syntax) in text, in order; a match
/// without a first group gives an empty string. Throws std::invalid_argument for a bad pattern.
inline std::vector<std::string> firstGroups(const std::string& text, const std::string& pattern) {
  struct Compiled {
    regex_t re{};
    explicit Compiled(const std::string& p) {
      if (regcomp(&re, p.c_str(), REG_EXTENDED) != 0) {
        throw std::invalid_argument("firstGroups: not a POSIX extended regular expression: " + p);
      }
    }
    ~Compiled() { regfree(&re); }
    Compiled(const Compiled&) = delete;
    Compiled& operator=(const Compiled&) = delete;
  } compiled(pattern);
  std::vector<std::string> found;
  regmatch_t match[2];
  std::size_t at = 0;
  while (at <= text.size() &&
         regexec(&compiled.re, text.c_str() + at, 2, match, at > 0 ? REG_NOTBOL : 0) == 0) {
    found.emplace_back(
        match[1].rm_so < 0
            ? std::string()
            : text.substr(at + static_cast<std::size_t>(match[1].rm_so),
                          static_cast<std::size_t>(match[1].rm_eo - match[1].rm_so)));
    // Past this match; one character on after an empty one.
    at += static_cast<std::size_t>(match[0].rm_eo) + (match[0].rm_eo > match[0].rm_so ? 0 : 1);
  }
  return found;
}

}  // namespace tether::test
