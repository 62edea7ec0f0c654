#pragma once
/// Time-optimal rest-to-rest moves of a motor limited by a torque-speed (pull-out) curve, as for
/// the stepper motor of the report's FIG. 67 ("Shaping Look-up Table for Arbitrary Commands": a
/// trapezoid is not time optimal when the torque falls with speed; looking up the largest torque
/// at each speed gives the optimal move, which is then shaped).
///
/// The curve is a table of speeds (rad/s, from 0, strictly increasing) and the largest torque at
/// each (N m, > 0, non-increasing with speed), interpolated linearly; with the inertia (kg m^2)
/// it limits the acceleration to a(w) = torque(w) / inertia. The move accelerates along a(w),
/// cruises at w_max if it gets there, and decelerates along the mirror image (the same torque
/// brakes), which is time optimal for this symmetric limit. Positions in rad.

#include <cstddef>
#include <vector>

#include "quell/core/signal.hpp"
#include "quell/shaping/impulse_sequence.hpp"

namespace quell::profiles {

struct TorqueSpeedCurve {
  std::vector<double> speed_rad_s;  ///< from 0, strictly increasing
  std::vector<double> torque_n_m;   ///< > 0, non-increasing
};

class TorqueLimitedMove {
 public:
  /// A move of distance_rad (> 0) within the curve, the inertia (kg m^2, > 0) and w_max_rad_s
  /// (> 0, <= the table's last speed). Throws std::invalid_argument naming the entry and the rule
  /// for a bad table (fewer than 2 points, first speed not 0, speeds not increasing, torque not
  /// finite, <= 0 or increasing with speed) or bad limits.
  TorqueLimitedMove(double distance_rad, const TorqueSpeedCurve& curve, double inertia_kg_m2,
                    double w_max_rad_s);

  [[nodiscard]] double duration_s() const { return 2.0 * t_accel_ + t_cruise_; }
  /// Peak speed reached, rad/s (w_max unless the move is too short).
  [[nodiscard]] double peak_speed_rad_s() const { return w_peak_; }
  /// Position (rad) and speed (rad/s) at time t_s; at rest at 0 before 0 and at the distance
  /// after the end.
  void at(double t_s, double& position_rad, double& speed_rad_s) const;
  /// Positions sampled every dt_s (> 0) from 0 to the first sample at or after the end.
  [[nodiscard]] Signal sample(double dt_s) const;

 private:
  /// Speed (rad/s) and distance (rad) after accelerating for t_s (0 <= t_s <= t_accel_) along
  /// a(w); closed form on each linear piece of the curve.
  void accelerate_for(double t_s, double& w_rad_s, double& x_rad) const;

  // Pieces of the curve up to w_max: start speed, acceleration there, slope da/dw (1/s), and the
  // time (s) and distance (rad) at which the accelerating move reaches the piece's start.
  struct Piece {
    double w0 = 0.0, a0 = 0.0, slope = 0.0, t0 = 0.0, x0 = 0.0;
  };
  std::vector<Piece> pieces_;
  double distance_ = 0.0;
  double w_peak_ = 0.0;
  double t_accel_ = 0.0, x_accel_ = 0.0, t_cruise_ = 0.0;
};

/// The move sampled every dt_s and shaped by `shaper` (shaping::apply): the report's "shaped in
/// advance" optimal profile.
Signal shaped_samples(const TorqueLimitedMove& move, const shaping::ImpulseSequence& shaper,
                      double dt_s);

}  // namespace quell::profiles
