#include "protocol/impairment.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <vector>

namespace tether {
namespace {

class ParseError {
 public:
  ParseError(std::string_view option, std::string_view text)
      : prefix_(std::string(option) + " \"" + std::string(text) + "\": ") {}
  [[noreturn]] void fail(const std::string& message) const {
    throw std::invalid_argument(prefix_ + message);
  }

 private:
  std::string prefix_;
};

/// Splits "12.5ms" into the number and the rest; false when there is no leading number.
bool splitNumber(std::string_view s, double& number, std::string& suffix) {
  const std::string copy(s);
  if (copy.empty() || std::isspace(static_cast<unsigned char>(copy[0]))) return false;
  char* end = nullptr;
  errno = 0;
  number = std::strtod(copy.c_str(), &end);
  if (end == copy.c_str() || errno == ERANGE || !std::isfinite(number)) return false;
  suffix.assign(end);
  return true;
}

TimeNs parseDuration(const ParseError& err, std::string_view token, std::string_view value) {
  double number = 0.0;
  std::string unit;
  const std::string what = "bad duration '" + std::string(token) + "': ";
  if (!splitNumber(value, number, unit)) err.fail(what + "not a number (e.g. 50ms)");
  double scale = 0.0;
  if (unit == "ns")
    scale = 1.0;
  else if (unit == "us")
    scale = 1e3;
  else if (unit == "ms")
    scale = 1e6;
  else if (unit == "s")
    scale = 1e9;
  else if (unit.empty())
    err.fail(what + "missing unit (use ns, us, ms or s)");
  else
    err.fail(what + "unknown unit '" + unit + "' (use ns, us, ms or s)");
  if (number < 0.0) err.fail(what + "must be >= 0");
  const double ns = number * scale;
  if (ns > 3600e9) err.fail(what + "must be at most 1 hour");
  return static_cast<TimeNs>(std::llround(ns));
}

double parseProbability(const ParseError& err, const std::string& what, std::string_view value) {
  double number = 0.0;
  std::string unit;
  if (!splitNumber(value, number, unit) || !(unit.empty() || unit == "%")) {
    err.fail(what + "not a probability (e.g. 5% or 0.05)");
  }
  if (unit == "%") number /= 100.0;
  if (number < 0.0 || number > 1.0) err.fail(what + "must be in [0, 1] (0% to 100%)");
  return number;
}

double parseRate(const ParseError& err, std::string_view token, std::string_view value) {
  double number = 0.0;
  std::string unit;
  const std::string what = "bad rate '" + std::string(token) + "': ";
  if (!splitNumber(value, number, unit)) err.fail(what + "not a number (e.g. 2Mbit)");
  double scale = 0.0;
  if (unit == "bit")
    scale = 1.0;
  else if (unit == "kbit" || unit == "Kbit")
    scale = 1e3;
  else if (unit == "Mbit" || unit == "mbit")
    scale = 1e6;
  else if (unit == "Gbit" || unit == "gbit")
    scale = 1e9;
  else if (unit.empty())
    err.fail(what + "missing unit (use bit, kbit, Mbit or Gbit)");
  else
    err.fail(what + "unknown unit '" + unit + "' (use bit, kbit, Mbit or Gbit)");
  if (!(number > 0.0)) err.fail(what + "must be > 0");
  return number * scale;
}

GilbertElliott parseGilbertElliott(const ParseError& err, std::string_view token,
                                   std::string_view value) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t colon = value.find(':', start);
    fields.push_back(value.substr(
        start, colon == std::string_view::npos ? std::string_view::npos : colon - start));
    if (colon == std::string_view::npos) break;
    start = colon + 1;
  }
  const std::string what = "bad Gilbert-Elliott loss '" + std::string(token) + "': ";
  if (fields.size() != 4) {
    err.fail(what + "needs 4 fields p_gb:p_bg:loss_good:loss_bad (got " +
             std::to_string(fields.size()) + ")");
  }
  static constexpr const char* kNames[4] = {"p_gb", "p_bg", "loss_good", "loss_bad"};
  double v[4];
  for (int i = 0; i < 4; ++i) {
    v[i] = parseProbability(err, what + "field " + kNames[i] + " '" + std::string(fields[i]) + "' ",
                            fields[i]);
  }
  GilbertElliott ge;
  ge.enabled = true;
  ge.p_gb = v[0];
  ge.p_bg = v[1];
  ge.loss_good = v[2];
  ge.loss_bad = v[3];
  return ge;
}

std::string formatDuration(TimeNs ns) {
  if (ns % 1'000'000'000 == 0 && ns != 0) return std::to_string(ns / 1'000'000'000) + "s";
  if (ns % 1'000'000 == 0) return std::to_string(ns / 1'000'000) + "ms";
  if (ns % 1'000 == 0) return std::to_string(ns / 1'000) + "us";
  return std::to_string(ns) + "ns";
}

std::string formatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

std::string formatPercent(double p) {
  return formatNumber(p * 100.0) + "%";
}

std::string formatRate(double bps) {
  if (bps >= 1e9 && std::fmod(bps, 1e9) == 0.0) return formatNumber(bps / 1e9) + "Gbit";
  if (bps >= 1e6 && std::fmod(bps, 1e6) == 0.0) return formatNumber(bps / 1e6) + "Mbit";
  if (bps >= 1e3 && std::fmod(bps, 1e3) == 0.0) return formatNumber(bps / 1e3) + "kbit";
  return formatNumber(bps) + "bit";
}

}  // namespace

bool ImpairmentConfig::active() const {
  return delay > 0 || jitter > 0 || loss > 0.0 || ge.enabled || duplicate > 0.0 || rate_bps > 0.0;
}

std::string ImpairmentConfig::describe() const {
  if (!active()) return "none";
  std::string s;
  auto add = [&s](const std::string& item) {
    s += (s.empty() ? "" : ",") + item;
  };
  if (delay > 0) add("delay=" + formatDuration(delay));
  if (jitter > 0) {
    add("jitter=" + formatDuration(jitter));
    add(std::string("dist=") +
        (distribution == JitterDistribution::kNormal ? "normal" : "uniform"));
  }
  if (loss > 0.0) add("loss=" + formatPercent(loss));
  if (ge.enabled) {
    add("ge=" + formatNumber(ge.p_gb) + ":" + formatNumber(ge.p_bg) + ":" +
        formatNumber(ge.loss_good) + ":" + formatNumber(ge.loss_bad));
  }
  add(std::string("reorder=") + (reorder ? "on" : "off"));
  if (duplicate > 0.0) add("dup=" + formatPercent(duplicate));
  if (rate_bps > 0.0) add("rate=" + formatRate(rate_bps));
  add("seed=" + std::to_string(seed));
  return s;
}

ImpairmentConfig parseImpairment(std::string_view text, std::string_view option) {
  ImpairmentConfig config;
  if (text.empty() || text == "none") return config;
  const ParseError err(option, text);
  static constexpr std::array<std::string_view, 9> kKeys = {
      "delay", "jitter", "dist", "loss", "ge", "reorder", "dup", "rate", "seed"};
  std::array<bool, kKeys.size()> seen{};
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string_view token = text.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    if (token.empty()) err.fail("empty item (two commas, or a comma at either end)");
    const std::size_t eq = token.find('=');
    if (eq == std::string_view::npos) err.fail("'" + std::string(token) + "' is not key=value");
    const std::string_view key = token.substr(0, eq);
    const std::string_view value = token.substr(eq + 1);
    const auto it = std::find(kKeys.begin(), kKeys.end(), key);
    if (it == kKeys.end()) {
      err.fail("unknown key '" + std::string(key) + "' in '" + std::string(token) +
               "' (keys: delay, jitter, dist, loss, ge, reorder, dup, rate, seed)");
    }
    const std::size_t index = static_cast<std::size_t>(it - kKeys.begin());
    if (seen[index]) err.fail("'" + std::string(key) + "' given twice");
    seen[index] = true;
    if (key == "delay") {
      config.delay = parseDuration(err, token, value);
    } else if (key == "jitter") {
      config.jitter = parseDuration(err, token, value);
    } else if (key == "dist") {
      if (value == "uniform")
        config.distribution = JitterDistribution::kUniform;
      else if (value == "normal")
        config.distribution = JitterDistribution::kNormal;
      else
        err.fail("bad distribution '" + std::string(token) + "': use uniform or normal");
    } else if (key == "loss") {
      config.loss = parseProbability(err, "bad probability '" + std::string(token) + "': ", value);
    } else if (key == "ge") {
      config.ge = parseGilbertElliott(err, token, value);
    } else if (key == "reorder") {
      if (value == "on")
        config.reorder = true;
      else if (value == "off")
        config.reorder = false;
      else
        err.fail("bad switch '" + std::string(token) + "': use on or off");
    } else if (key == "dup") {
      config.duplicate =
          parseProbability(err, "bad probability '" + std::string(token) + "': ", value);
    } else if (key == "rate") {
      config.rate_bps = parseRate(err, token, value);
    } else {  // seed
      const std::string digits(value);
      char* end = nullptr;
      errno = 0;
      const unsigned long long seed = std::strtoull(digits.c_str(), &end, 10);
      if (digits.empty() || digits[0] == '-' || *end != '\0' || errno == ERANGE) {
        err.fail("bad seed '" + std::string(token) + "': not an unsigned integer");
      }
      config.seed = seed;
    }
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return config;
}

LinkImpairment parseLinkImpairment(std::string_view both, std::string_view up,
                                   std::string_view down) {
  LinkImpairment link;
  const ImpairmentConfig shared = parseImpairment(both, "--impair");
  link.up = up.empty() ? shared : parseImpairment(up, "--impair-up");
  link.down = down.empty() ? shared : parseImpairment(down, "--impair-down");
  // One string for both directions must not make the two directions lose the same packets.
  if (up.empty() && down.empty()) link.down.seed = shared.seed + 1;
  return link;
}

ImpairmentModel::ImpairmentModel(const ImpairmentConfig& config)
    : config_(config),
      loss_rng_(config.seed, 1),
      ge_rng_(config.seed, 2),
      dup_rng_(config.seed, 3),
      delay_rng_(config.seed, 4) {}

bool ImpairmentModel::decideLoss() {
  bool lost = loss_rng_.bernoulli(config_.loss);
  if (config_.ge.enabled) {
    const GilbertElliott& ge = config_.ge;
    lost = ge_rng_.bernoulli(ge_bad_ ? ge.loss_bad : ge.loss_good) || lost;
    ge_bad_ = ge_bad_ ? !ge_rng_.bernoulli(ge.p_bg) : ge_rng_.bernoulli(ge.p_gb);
  }
  return lost;
}

TimeNs ImpairmentModel::drawDelay() {
  double d = static_cast<double>(config_.delay);
  if (config_.jitter > 0) {
    const double j = static_cast<double>(config_.jitter);
    d += config_.distribution == JitterDistribution::kNormal
             ? j * delay_rng_.normal()
             : j * (2.0 * delay_rng_.uniform() - 1.0);
  }
  return d > 0.0 ? static_cast<TimeNs>(std::llround(d)) : 0;
}

TimeNs ImpairmentModel::deliveryTime(TimeNs now, std::size_t bytes) {
  TimeNs departure = now;
  if (config_.rate_bps > 0.0) {
    const TimeNs start = std::max(now, link_free_);
    departure = start + static_cast<TimeNs>(std::llround(static_cast<double>(bytes) * 8.0 /
                                                         config_.rate_bps * 1e9));
    link_free_ = departure;
  }
  TimeNs due = departure + drawDelay();
  if (!config_.reorder) {
    due = std::max(due, last_due_);
    last_due_ = due;
  }
  return due;
}

PacketFate ImpairmentModel::schedule(TimeNs now, std::size_t bytes) {
  ++submitted_;
  PacketFate fate;
  if (decideLoss()) {
    ++lost_;
    return fate;
  }
  fate.copies = dup_rng_.bernoulli(config_.duplicate) ? 2 : 1;
  if (fate.copies == 2) ++duplicated_;
  for (int i = 0; i < fate.copies; ++i)
    fate.due[static_cast<std::size_t>(i)] = deliveryTime(now, bytes);
  return fate;
}

}  // namespace tether
