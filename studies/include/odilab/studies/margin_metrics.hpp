#pragma once

/// @file
/// The metrics of a constrained margin over a run, one accumulator for the single-constraint
/// loop (closed_loop.hpp) and the robot loop (simulation.hpp), and for a row, a constraint or a
/// group of constraints alike (docs/method.md, "Closed loop and metrics").
///
/// Over the ticks k = 0 .. K (the final state included), with h_k the TRUE margin (position
/// rows: s - bound [m, rad]; velocity rows: sdot - bound [m/s, rad/s]) and s_k the constrained
/// quantity:
/// * min_h = min_k h_k (and any interior minimum reported between ticks), max_violation =
///   max(0, -min_h), min_value = min_k s_k;
/// * time_in_violation = dt * (number of ticks at which some observed margin is below
///   -kViolationTolerance);
/// * over the controlled ticks, with u_k the commanded acceleration of the margin (position
///   rows: h'' = J_s vdot* + Jdot_s v - bound''; velocity rows: the rate of sdot - bound):
///   activations (ticks that activate a row), active ticks (row-ticks in the QP), and the
///   chattering index
///       C = sum over consecutive active ticks (k - 1 and k both active) of |u_k - u_k-1|,
///           divided by dt * (active ticks),                                  [unit / s^3]
///   0 when never active. A constraint's or a group's C is the total variation of all its
///   rows over all their active ticks (merge()).
/// * position rows, from the TRUE margin rate hd_k (observe_rate()):
///   - the jerk of the margin velocity, the mean of |hd_k - 2 hd_k-1 + hd_k-2| / dt^2 over the
///     active ticks k whose three rates were observed (the second difference of the rate: the
///     third derivative of h, exact at t_k-1 for a cubic hd(t))                  [unit / s^3];
///   - the time to stop, the longest time from an activation at which hd < -kStopRate to the
///     first later tick with hd >= -kStopRate [s]; 0 when no row ever activated approaching,
///     +infinity when some row is still approaching at the end of the run.
/// A constraint's or a group's jerk is the mean over all its rows' terms, its time to stop the
/// longest of its rows'.

#include <limits>

namespace odilab::studies {

/// Margins above -kViolationTolerance [m, rad; per s for velocity rows] do not count as
/// violated: a margin that converges onto its bound (h -> 0) would otherwise count rounding
/// (1e-13) as violation time.
inline constexpr double kViolationTolerance = 1e-6;

/// A margin rate at or above -kStopRate [m/s, rad/s] counts as stopped (time to stop).
inline constexpr double kStopRate = 1e-3;

/// The metrics of a margin (or of several, aggregated).
struct MarginMetrics {
  double min_h = std::numeric_limits<double>::infinity();      ///< [m, rad; per s velocity rows]
  double max_violation = 0;                                    ///< max(0, -min_h)
  double time_in_violation_s = 0;                              ///< [s]
  double min_value = std::numeric_limits<double>::infinity();  ///< min of the quantity s
  double chattering = 0;      ///< [unit/s^3 position rows, unit/s^2 velocity rows]
  double rate_jerk = 0;       ///< mean |third derivative of h| over active ticks [unit/s^3]
  double time_to_stop_s = 0;  ///< [s], +infinity: still approaching at the end
  long activations = 0;
  long active_ticks = 0;
};

/// C = total_variation / (dt * active_ticks), 0 without active ticks.
double chattering_index(double total_variation, long active_ticks, double dt_s);

/// Accumulates MarginMetrics. Per tick: observe() every margin of the row (one) or of the rows
/// of a constraint or group (several), then end_tick(); command() once per controlled tick and
/// row. Does not allocate.
class MarginAccumulator {
 public:
  /// Forgets everything.
  void reset() noexcept { *this = MarginAccumulator(); }
  /// A true margin h and its quantity s at this tick.
  void observe(double h, double value) noexcept;
  /// The true margin rate hd at this tick (position rows; once per tick, before command()).
  void observe_rate(double hd) noexcept;
  /// A minimum of the margin between two ticks (the scalar loop's exact inter-tick minimum):
  /// enters min_h only.
  void observe_minimum(double h) noexcept;
  /// Closes the tick: counts it as violated if an observed margin was below the tolerance.
  void end_tick() noexcept;
  /// The controller's row this tick: activated, in the QP, and the commanded margin
  /// acceleration u (read only when active).
  void command(bool activated, bool active, double u) noexcept;
  /// Adds the command totals of `row` (activations, active ticks, total variation, jerk terms,
  /// longest stop): a
  /// constraint or group over its rows. Margins are observed directly, not merged, so that a
  /// tick violated by two rows counts once.
  void merge_commands(const MarginAccumulator& row) noexcept;

  /// The metrics so far for control period dt.
  MarginMetrics result(double dt_s) const noexcept;
  /// True if the last end_tick() closed a violated tick.
  bool last_tick_violated() const noexcept { return last_violated_; }

 private:
  double min_h_ = std::numeric_limits<double>::infinity();
  double min_value_ = std::numeric_limits<double>::infinity();
  long violation_ticks_ = 0;
  bool violated_ = false;
  bool last_violated_ = false;
  double total_variation_ = 0;
  long activations_ = 0;
  long active_ticks_ = 0;
  bool previous_active_ = false;
  double previous_u_ = 0;
  // Rates hd_k, hd_k-1, hd_k-2 of the last three observe_rate() calls, and how many there were.
  double rate_[3] = {0, 0, 0};
  long rate_ticks_ = 0;
  double jerk_sum_ = 0;  // sum of |second difference of hd| [unit/s]
  long jerk_terms_ = 0;
  long stop_start_ = -1;    // tick index of the activation being stopped, -1: none
  long longest_stop_ = 0;   // [ticks]
  bool open_stop_ = false;  // merged: some row still approaching at the end
};

}  // namespace odilab::studies
