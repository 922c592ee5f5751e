#pragma once
/// @file desired_attitude.hpp
/// Desired attitude of section 3: theta_des and phi_des from the translational virtual input
/// u_t, psi_des set independently, the flip schedule of eq. 30, and the thrust from u_t
/// (the formula before eq. 28).

#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

namespace vpflip::control {

/// Axis of the flip schedule of eq. 30.
enum class FlipAxis {
  kRoll,   ///< phi_des is scheduled, as in the paper. Default.
  kPitch,  ///< theta_des is scheduled instead (extension beyond the paper).
};

/// Reading "theta_des" of section 3's theta_des formula.
enum class ThetaDesReading {
  kAtan,   ///< arctan(num / (u_t3 + g)) as printed: in (-pi/2, pi/2). Default.
  kAtan2,  ///< atan2(num, u_t3 + g): keeps the quadrant when u_t3 + g < 0.
};

/// Reading "thrust_projection" of the thrust formula before eq. 28.
enum class ThrustProjectionReading {
  kColumn,  ///< T = m R3^T (u_t + g e3) with R3 the third column of R, as eq. 40 does. Default.
  kRow,     ///< T = m sum_j [R]_{3,j} (u_t + g e3)_j, the third row as printed.
};

/// The flip schedule of eq. 30.
struct FlipSchedule {
  double value = 3.141592653589793;  ///< flip value [rad]; pi for a flip, 2 pi for a full turn
  double t1 = 1.0;                        ///< start of the flip [s]
  double t2 = 2.0;                        ///< end of the flip [s]
  FlipAxis axis = FlipAxis::kRoll;
  bool enabled = true;

  /// Throws InvalidArgument unless 0 <= t1 < t2 and everything is finite.
  void validate() const;
  /// Eq. 30: the scheduled angle given the unscheduled one (phi_des,f or theta_des).
  /// t < t1: angle_f; t1 <= t < t2: value; t >= t2: angle_f + value
  /// (reading "eq30_at_t2": the paper leaves t = t2 undefined; it takes the last branch).
  double apply(double t, double angle_f) const;

  /// Every field as f(name, member pointer, doc).
  template <class F>
  static void fields(F&& f) {
    f("value", &FlipSchedule::value, "flip value of eq. 30: pi (flip) or 2 pi (full turn) [rad]");
    f("t1", &FlipSchedule::t1, "start of the flip [s]");
    f("t2", &FlipSchedule::t2, "end of the flip [s]");
    f("axis", &FlipSchedule::axis, "scheduled angle (pitch is an extension)");
    f("enabled", &FlipSchedule::enabled, "apply the flip schedule of eq. 30");
  }
};

struct DesiredAttitudeConfig {
  double psi_des = 0.0;  ///< desired yaw, set independently [rad]
  ThetaDesReading theta_reading = ThetaDesReading::kAtan;
  FlipSchedule flip;

  /// Every field as f(name, member pointer, doc).
  template <class F>
  static void fields(F&& f) {
    f("psi_des", &DesiredAttitudeConfig::psi_des, "desired yaw, set independently (section 3) [rad]");
    f("theta_reading", &DesiredAttitudeConfig::theta_reading, "reading 'theta_des': arctan or atan2");
    f("flip", &DesiredAttitudeConfig::flip, "the flip schedule of eq. 30");
  }
};

/// Output of DesiredAttitude::update().
struct DesiredAttitudeOutput {
  Vec3 euler_des = Vec3::Zero();  ///< (phi_des, theta_des, psi_des) after eq. 30 [rad]
  Vec3 euler_des_unscheduled = Vec3::Zero();  ///< (phi_des,f, theta_des, psi_des) [rad]
  Mat3 R_d = Mat3::Identity();    ///< R_ZYX(euler_des), section 3 [-]
  bool asin_clipped = false;      ///< phi_des's arcsin argument was outside [-1, 1]
};

/// Section 3: theta_des = arctan((u1 c_psi + u2 s_psi) / (u3 + g)),
/// phi_des,f = arcsin((u1 s_psi - u2 c_psi) / |u + g e3|) (argument clipped to [-1, 1]),
/// then eq. 30 and R_d = R_ZYX(phi_des, theta_des, psi_des).
class DesiredAttitude {
 public:
  DesiredAttitude(const QuadrotorParams& params, const DesiredAttitudeConfig& config);
  /// @param t time [s]  @param u_t translational virtual input (an acceleration) [m/s^2]
  void update(double t, const Vec3& u_t, DesiredAttitudeOutput& out) const;
  const DesiredAttitudeConfig& config() const { return config_; }

 private:
  double g_;
  DesiredAttitudeConfig config_;
};

/// Thrust from the virtual input (the formula before eq. 28) [N].
/// @param R attitude (body to inertial)  @param u_t [m/s^2]
double thrust_from_virtual_input(const QuadrotorParams& params, const Mat3& R, const Vec3& u_t,
                                 ThrustProjectionReading reading = ThrustProjectionReading::kColumn);

}  // namespace vpflip::control
