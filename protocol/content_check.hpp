#pragma once
// The content verdict of one sample: its numbers are checked field by field, and the first field
// that fails each kind of check is kept, so that the verdict names what was wrong. NaN beats Inf
// beats bounds, so the reason does not depend on the order of the fields.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace tether {

enum class RejectReason : std::uint8_t {
  kNotANumber,
  kInfinite,
  kOutOfBounds,
  kStale,
  kFuture,
  kDuplicate,
  kReordered,
};
inline constexpr std::size_t kRejectReasonCount = 7;

/// "not_a_number", "infinite", "out_of_bounds", "stale", "future", "duplicate", "reordered".
const char* rejectReasonName(RejectReason reason);

/// Why a sample's content was refused: the reason and the field it was found in (a static string
/// such as "q" or "base_pose_world.orientation").
struct ContentError {
  RejectReason reason = RejectReason::kOutOfBounds;
  const char* field = "";
};
/// "<reason> in <field>", e.g. "not_a_number in dq". Allocates (not for the control path).
std::string describe(const ContentError& error);

/// Accumulates the first failing field of each kind over a sample's numbers. Allocates nothing.
class ContentCheck {
 public:
  void finite(const char* field, const double* v, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isnan(v[i])) {
        if (nan_ == nullptr) nan_ = field;
      } else if (std::isinf(v[i])) {
        if (inf_ == nullptr) inf_ = field;
      }
    }
  }
  void finite(const char* field, double v) { finite(field, &v, 1); }
  /// Euclidean norm of v[0..n) at most max.
  void norm(const char* field, const double* v, std::size_t n, double max) {
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i) s += v[i] * v[i];
    require(field, std::sqrt(s) <= max);
  }
  /// Every |v[i]| at most max.
  void each(const char* field, const double* v, std::size_t n, double max) {
    for (std::size_t i = 0; i < n; ++i) require(field, std::abs(v[i]) <= max);
  }
  /// (w, x, y, z) of norm 1 within tolerance.
  void unitQuaternion(const char* field, const double* q, double tolerance) {
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    require(field, std::abs(n - 1.0) <= tolerance);
  }
  /// Every v[i] in [0, max] (cumulative energies).
  void nonNegative(const char* field, const double* v, std::size_t n, double max) {
    for (std::size_t i = 0; i < n; ++i) require(field, v[i] >= 0.0 && v[i] <= max);
  }
  void require(const char* field, bool ok) {
    if (!ok && bounds_ == nullptr) bounds_ = field;
  }

  std::optional<ContentError> verdict() const {
    if (nan_ != nullptr) return ContentError{RejectReason::kNotANumber, nan_};
    if (inf_ != nullptr) return ContentError{RejectReason::kInfinite, inf_};
    if (bounds_ != nullptr) return ContentError{RejectReason::kOutOfBounds, bounds_};
    return std::nullopt;
  }
  bool finiteSoFar() const { return nan_ == nullptr && inf_ == nullptr; }

 private:
  const char* nan_ = nullptr;
  const char* inf_ = nullptr;
  const char* bounds_ = nullptr;
};

/// The reason alone (the counters' view of a verdict).
inline std::optional<RejectReason> reasonOf(const std::optional<ContentError>& error) {
  return error ? std::optional<RejectReason>(error->reason) : std::nullopt;
}

}  // namespace tether
