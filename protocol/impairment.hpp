#pragma once
// Network impairments injected on the sending side of a stream (these machines have no netem):
// constant delay plus jitter, Bernoulli and Gilbert-Elliott loss, reordering allowed or not,
// duplication, a bandwidth cap. Seeded and driven by the caller's clock, so a lockstep run is
// deterministic. The command-line form is the same on every executable:
//   --impair delay=50ms,jitter=10ms,loss=5%,seed=1
//   keys: delay, jitter (durations: ns, us, ms, s), dist=uniform|normal, loss, dup (5% or 0.05),
//         ge=p_gb:p_bg:loss_good:loss_bad, reorder=on|off, rate (bit, kbit, Mbit, Gbit), seed.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "common/clock.hpp"
#include "protocol/random.hpp"

namespace tether {

enum class JitterDistribution { kUniform, kNormal };

/// Two-state burst loss: per packet the loss probability of the current state, then a transition
/// good->bad with p_gb or bad->good with p_bg. Mean bad run 1/p_bg, P(bad) = p_gb / (p_gb + p_bg).
struct GilbertElliott {
  bool enabled = false;
  double p_gb = 0.0;
  double p_bg = 1.0;
  double loss_good = 0.0;
  double loss_bad = 1.0;
};

struct ImpairmentConfig {
  TimeNs delay = 0;   // constant one-way delay
  TimeNs jitter = 0;  // uniform: half-width of delay +- jitter; normal: standard deviation
  JitterDistribution distribution = JitterDistribution::kUniform;
  double loss = 0.0;       // Bernoulli loss probability
  GilbertElliott ge;       // burst loss, on top of the Bernoulli loss
  bool reorder = false;    // off: a packet never overtakes an earlier one (jitter then queues)
  double duplicate = 0.0;  // probability of sending a second copy (with its own delay)
  double rate_bps = 0.0;   // bandwidth cap in bit/s; 0: none
  std::uint64_t seed = 1;

  /// False when packets pass untouched.
  bool active() const;
  /// The canonical command-line string, e.g. "delay=50ms,jitter=10ms,loss=5%,seed=1" ("none").
  std::string describe() const;
};

/// Parses the --impair string ("" or "none": no impairment). Throws std::invalid_argument with a
/// message that starts with `option` and the whole string and names the bad token, e.g.
///   --impair "delay=50xs": bad duration 'delay=50xs': unknown unit 'xs' (use ns, us, ms or s)
ImpairmentConfig parseImpairment(std::string_view text, std::string_view option = "--impair");

/// The two directions of a link as configured on the operator side: --impair applies to both,
/// --impair-up (operator -> robot) and --impair-down (robot -> operator) override it.
struct LinkImpairment {
  ImpairmentConfig up;
  ImpairmentConfig down;
};
LinkImpairment parseLinkImpairment(std::string_view both, std::string_view up,
                                   std::string_view down);

/// The fate of each packet: lost, or one or two copies each with its delivery time.
struct PacketFate {
  int copies = 0;  // 0: lost
  std::array<TimeNs, 2> due{};
};

/// The decisions of the impairment stage without the storage: deterministic for a seed.
class ImpairmentModel {
 public:
  explicit ImpairmentModel(const ImpairmentConfig& config);

  /// Decides a packet of `bytes` bytes on the wire handed over at `now`.
  PacketFate schedule(TimeNs now, std::size_t bytes);

  const ImpairmentConfig& config() const { return config_; }
  std::uint64_t submitted() const { return submitted_; }
  std::uint64_t lost() const { return lost_; }
  std::uint64_t duplicated() const { return duplicated_; }
  bool inBadState() const { return ge_bad_; }

 private:
  bool decideLoss();
  TimeNs drawDelay();
  TimeNs deliveryTime(TimeNs now, std::size_t bytes);

  ImpairmentConfig config_;
  Random loss_rng_;
  Random ge_rng_;
  Random dup_rng_;
  Random delay_rng_;
  bool ge_bad_ = false;
  TimeNs link_free_ = 0;         // bandwidth: when the previous packet has left
  TimeNs last_due_ = INT64_MIN;  // no reordering: deliveries never go back in time
  std::uint64_t submitted_ = 0;
  std::uint64_t lost_ = 0;
  std::uint64_t duplicated_ = 0;
};

}  // namespace tether
