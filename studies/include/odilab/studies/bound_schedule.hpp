#pragma once

/// @file
/// Time-varying bounds b(t) of a constraint x(t) >= b(t) (the margin is h = x - b), as in the
/// seed paper's Fig. 6 and Fig. 11: constant, piecewise linear, or a sine.
///
/// Text syntax (parse(); whitespace around tokens is ignored):
/// * `v`                          constant b = v [m];
/// * `t1:v1;t2:v2;...`            piecewise linear through the knots (t_i [s], v_i [m]), times
///                                strictly increasing, at least one knot; `,` may replace `;`.
///                                Before t1 the bound is v1, after the last knot the last value;
/// * `sine:offset:amplitude:freq` b = offset + amplitude sin(2 pi freq t) [m, m, Hz], freq >= 0.
/// to_text() writes the canonical form (with `;`, so that it fits in a CSV cell and reads back).

#include <string>
#include <string_view>
#include <vector>

namespace odilab::studies {

/// Kind of schedule.
enum class BoundKind { Constant, PiecewiseLinear, Sine };

/// The bound at one time.
struct BoundSample {
  double value_m = 0;     ///< b(t) [m]
  double rate_mps = 0;    ///< b'(t) [m/s] (piecewise linear: slope of the segment [t_i, t_i+1)
                          ///< containing t, 0 outside the knots)
  double accel_mps2 = 0;  ///< b''(t) [m/s^2] (0 for constant and piecewise linear)
};

/// One knot of a piecewise-linear schedule.
struct BoundKnot {
  double t_s;      ///< [s]
  double value_m;  ///< [m]
};

/// A bound schedule. Immutable after construction; at() does not allocate.
class BoundSchedule {
 public:
  /// b = 0.
  BoundSchedule() = default;

  /// Constant bound; throws core::InvalidInput naming `parameter` if not finite.
  static BoundSchedule constant(double value_m, const std::string& parameter = "bound");
  /// Piecewise linear through `knots` (>= 1, finite, times strictly increasing); throws
  /// core::InvalidInput naming `parameter` otherwise.
  static BoundSchedule piecewise_linear(std::vector<BoundKnot> knots,
                                        const std::string& parameter = "bound");
  /// offset + amplitude sin(2 pi frequency t); all finite, frequency >= 0; throws
  /// core::InvalidInput naming `parameter` otherwise.
  static BoundSchedule sine(double offset_m, double amplitude_m, double frequency_hz,
                            const std::string& parameter = "bound");
  /// Parses the syntax of the file comment; throws core::InvalidInput naming `parameter` on
  /// malformed text (empty, unknown keyword, missing or extra fields, non-finite numbers,
  /// times not strictly increasing).
  static BoundSchedule parse(std::string_view text, const std::string& parameter = "bound");

  /// b, b', b'' at time t [s].
  BoundSample at(double t_s) const noexcept;
  /// Canonical text (parse(to_text()) gives the same schedule).
  std::string to_text() const;

  BoundKind kind() const noexcept { return kind_; }
  /// Knots (piecewise linear; one knot (0, value) for a constant bound; empty for a sine).
  const std::vector<BoundKnot>& knots() const noexcept { return knots_; }

 private:
  BoundKind kind_ = BoundKind::Constant;
  std::vector<BoundKnot> knots_{{0.0, 0.0}};
  double offset_m_ = 0;
  double amplitude_m_ = 0;
  double frequency_hz_ = 0;
};

}  // namespace odilab::studies
