#pragma once

/// @file
/// The position servo's reference inside one tick: the cubic Hermite curve through the
/// previous set-point (q0, v0) at the start of the tick and the new one (q1, v1) at its end.
///
/// With s = (t - t_k) / dt in [0, 1] and the Hermite basis
///   h00 = 2s^3 - 3s^2 + 1,  h10 = s^3 - 2s^2 + s,  h01 = -2s^3 + 3s^2,  h11 = s^3 - s^2,
/// the reference is
///   q*(t) = h00 q0 + h10 dt v0 + h01 q1 + h11 dt v1,
///   v*(t) = dq*/dt = (h00' q0 + h01' q1) / dt + h10' v0 + h11' v1,
/// so q*(t_k) = q0, v*(t_k) = v0, q*(t_k+1) = q1, v*(t_k+1) = v1: consecutive ticks join with
/// continuous q* and v*. The curve reproduces every polynomial of degree <= 3 exactly; in
/// particular a reference double-integrated from a held acceleration a
/// (q1 = q0 + dt v0 + dt^2 a / 2, v1 = v0 + dt a) gives q*(t) = q0 + v0 tau + a tau^2 / 2 and
/// v*(t) = v0 + a tau, tau = t - t_k.

#include <algorithm>

namespace odilab::plants {

/// A reference value and its rate [rad, rad/s or m, m/s].
struct ReferencePoint {
  double q = 0;
  double v = 0;
};

/// The Hermite reference at tau = t - t_k in a tick of length dt > 0 (tau is clamped to
/// [0, dt]).
constexpr ReferencePoint hermite_reference(double q0, double v0, double q1, double v1, double dt,
                                           double tau) {
  const double s = std::clamp(tau / dt, 0.0, 1.0);
  const double s2 = s * s;
  const double s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1;
  const double h10 = s3 - 2 * s2 + s;
  const double h01 = -2 * s3 + 3 * s2;
  const double h11 = s3 - s2;
  const double d00 = 6 * s2 - 6 * s;  // dh00/ds; dh01/ds = -d00
  const double d10 = 3 * s2 - 4 * s + 1;
  const double d11 = 3 * s2 - 2 * s;
  return {h00 * q0 + h10 * dt * v0 + h01 * q1 + h11 * dt * v1,
          d00 * (q0 - q1) / dt + d10 * v0 + d11 * v1};
}

}  // namespace odilab::plants
