#pragma once
/// \file sensors.hpp
/// Sensor models of the simulator: GPS/INS errors (first-order Gauss–Markov position error, white
/// velocity error, a part common to both receivers), the ship's and the UAV's GPS/INS built on
/// them, and a feature-level camera that projects every tag corner of the pad. Each model owns
/// its random stream, seeded explicitly (or is handed one); nothing here reads a clock.

#include <cstdint>
#include <optional>
#include <random>
#include <utility>
#include <string_view>

#include "camera/pinhole.hpp"
#include "pad/pad.hpp"
#include "sim/ship_motion.hpp"
#include "stack/measurements.hpp"

namespace ffibvs::sim {

/// GPS/INS error model. Position error per axis: v[k+1] = exp(-k Ts) v[k] + eta[k] with
/// eta ~ N(0, sigma^2) at the reference sample time Ts_ref; for another Ts the driving noise is
/// rescaled so that the stationary variance sigma^2 / (1 - exp(-2 k Ts_ref)) is unchanged.
/// Defaults: Beard & McLain, Small Unmanned Aircraft (k = 1/1100 s^-1, sigma_n = sigma_e = 0.21 m,
/// sigma_d = 0.40 m at Ts_ref = 1 s); velocity error white, 0.05 m/s (the paper).
struct GpsErrorParams {
  double k_per_s = 1.0 / 1100.0;        ///< Inverse correlation time [1/s].
  double sigma_ne_m = 0.21;             ///< Driving noise, north and east, at Ts_ref [m].
  double sigma_d_m = 0.40;              ///< Driving noise, down, at Ts_ref [m].
  double ts_ref_s = 1.0;                ///< Sample time the sigmas refer to [s].
  double sigma_vel_mps = 0.05;          ///< White velocity error per axis [m/s].
  double rate_hz = 10.0;                ///< Output rate [Hz].
  double latency_s = 0.0;               ///< Delay from measurement to arrival [s].
  void validate(std::string_view prefix) const;
  /// Stationary standard deviation of the position error per axis (north/east, down) [m].
  double stationary_sigma_ne_m() const;
  double stationary_sigma_d_m() const;
};

/// A first-order Gauss–Markov process in 3 axes, sampled at a fixed Ts.
class GaussMarkov3 {
 public:
  /// Starts from a draw of the stationary distribution.
  GaussMarkov3(const GpsErrorParams& p, double ts_s, std::mt19937_64& rng);
  /// Advances one sample and returns the new error [m].
  const Vec3& next(std::mt19937_64& rng);
  const Vec3& value() const { return v_; }

 private:
  double phi_;
  Vec3 sigma_eta_;
  Vec3 v_;
  std::normal_distribution<double> n_{0.0, 1.0};
};

/// The part of the GPS position error common to two receivers that see the same satellites: a
/// first-order Gauss-Markov process with the given parameters (stationary from the start) on a
/// fixed 0.1 s grid, linearly interpolated in between, so that its value at t does not depend on
/// who asks when. Queries must be non-decreasing in time. One per run, shared by the ship and UAV
/// receivers (GpsReceiver): the world, synth and the kinematic loop draw the same common error
/// for the same seed.
class CommonGpsError {
 public:
  static constexpr double kGrid_s = 0.1;  ///< Grid step of the process [s].
  CommonGpsError(const GpsErrorParams& p, std::uint64_t seed);
  /// Error at t_s [s] (>= the previous query) [m].
  Vec3 at(double t_s);

 private:
  Vec3 next(const Vec3& v);
  std::mt19937_64 rng_;
  std::normal_distribution<double> n_{0.0, 1.0};
  double phi_;
  Vec3 sigma_;
  Vec3 a_ = Vec3::Zero(), b_ = Vec3::Zero();
  long k_ = 0;
};

/// One GPS/INS receiver's position and velocity measurement: its own Gauss-Markov position
/// error (GaussMarkov3 at the receiver's 1 / rate_hz, started stationary) mixed with the
/// common-mode error as sqrt(1 - f) own + sqrt(f) common (f = common_mode_fraction, the share of
/// the position-error variance the receivers have in common), and a white velocity error of
/// sigma_vel_mps per axis. Owns its random stream (one std::mt19937_64, seeded explicitly); the
/// sensors below draw their extra noise from it.
class GpsReceiver {
 public:
  /// p validated (prefix "gps"), common_mode_fraction in [0, 1] (InvalidParameter otherwise).
  GpsReceiver(const GpsErrorParams& p, double common_mode_fraction, std::uint64_t seed);
  /// The measurement at t_s [s] of a true position p_W_m [m] and velocity v_W_mps [m/s]: draws
  /// the next own error (3 normals) and the velocity error (3), adds common.at(t_s).
  void measure(double t_s, const Vec3& p_W_m, const Vec3& v_W_mps, CommonGpsError& common,
               Vec3& p_meas_W_m, Vec3& v_meas_W_mps);
  /// The next standard normal draw of the receiver's stream.
  double standard_normal() { return n01_(rng_); }
  /// Three standard normal draws, in the order z, y, x (see sensors.cpp).
  Vec3 standard_normal3();
  const GpsErrorParams& params() const { return p_; }

 private:
  GpsErrorParams p_;
  double w_own_, w_common_;
  std::mt19937_64 rng_;
  GaussMarkov3 own_;  // after rng_: its stationary start is drawn from it
  std::normal_distribution<double> n01_{0.0, 1.0};
};

/// The deck attitude (roll, pitch) an INS/MRU at the pad reports. Error model (ours, documented in
/// docs/simulator.md): a first-order Gauss-Markov bias per angle (stationary sigma bias_sigma_rad,
/// correlation time bias_tau_s, started stationary) plus white noise of noise_rad: 0.03 deg white
/// + 0.08 deg bias (300 s) is a mid-range marine MRU's 0.1 deg RMS (e.g. Kongsberg MRU 3: 0.08 deg;
/// SBG Ellipse: 0.1 deg). Off (enabled = false): the samples carry NaN, as a GPS without an INS.
struct DeckInsParams {
  bool enabled = true;
  double noise_rad = deg2rad(0.03);       ///< White error std per angle [rad] >= 0.
  double bias_sigma_rad = deg2rad(0.08);  ///< Stationary std of the bias per angle [rad] >= 0.
  double bias_tau_s = 300.0;              ///< Bias correlation time [s] > 0.
  void validate(std::string_view prefix) const;
};

/// The INS/MRU's roll and pitch at the sample times of the ship receiver. Owns its random stream
/// (seeded explicitly: the world gives it RandomStream::ShipIns), so it changes no other sensor's
/// draws. Per sample it draws, in this order: roll bias step, pitch bias step, roll noise, pitch
/// noise (nothing when disabled).
class DeckInsSensor {
 public:
  DeckInsSensor(const DeckInsParams& p, double sample_period_s, std::uint64_t seed);
  /// Measured (roll, pitch) of a deck whose true attitude is `deck` [rad]; NaN when disabled.
  std::pair<double, double> sample(const Euler& deck);
  const DeckInsParams& params() const { return p_; }

 private:
  DeckInsParams p_;
  double phi_ = 1.0, sigma_step_ = 0.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
  double bias_roll_ = 0.0, bias_pitch_ = 0.0;
};

/// The ship's GPS/INS at the pad centre (stack::ShipNavSample): a GpsReceiver at the pad plus a
/// white heading error. The world's closed loop, synth and the kinematic loop all sample the
/// ship through it. Per sample it draws, in this order: own position error, velocity error,
/// heading error; the caller draws whether or not it keeps the sample (link loss, dropouts), so
/// the stream stays aligned in time.
class ShipNavSensor {
 public:
  /// heading_noise_rad >= 0: white heading error std [rad].
  ShipNavSensor(const GpsErrorParams& gps, double heading_noise_rad, double common_mode_fraction,
                std::uint64_t seed);
  /// With an INS attitude (deck roll and pitch) from `ins` on its own stream `ins_seed`.
  ShipNavSensor(const GpsErrorParams& gps, double heading_noise_rad, double common_mode_fraction,
                std::uint64_t seed, const DeckInsParams& ins, std::uint64_t ins_seed);
  /// The sample taken at t_s [s] of a pad in deck state d (heading wrapped to (-pi, pi]); roll and
  /// pitch from the INS when there is one, NaN otherwise.
  stack::ShipNavSample sample(double t_s, const DeckState& d, CommonGpsError& common);
  const GpsErrorParams& gps() const { return gps_.params(); }

 private:
  GpsReceiver gps_;
  double heading_noise_rad_;
  std::optional<DeckInsSensor> ins_;
};

/// The UAV's GPS/INS (stack::UavNavSample): a GpsReceiver plus white roll, pitch and yaw errors.
/// Per sample it draws own position error, velocity error, attitude error, in this order.
class UavNavSensor {
 public:
  /// attitude_noise_rad >= 0: white roll/pitch/yaw error std [rad].
  UavNavSensor(const GpsErrorParams& gps, double attitude_noise_rad, double common_mode_fraction,
               std::uint64_t seed);
  /// The sample taken at t_s [s] of a UAV at p_W_m [m] with velocity v_W_mps [m/s] and
  /// attitude_rad (measured yaw wrapped to (-pi, pi]).
  stack::UavNavSample sample(double t_s, const Vec3& p_W_m, const Vec3& v_W_mps,
                             const Euler& attitude_rad, CommonGpsError& common);
  const GpsErrorParams& gps() const { return gps_.params(); }

 private:
  GpsReceiver gps_;
  double attitude_noise_rad_;
};

/// Feature-level camera: projects every corner of every tag, adds pixel noise, drops tags that
/// leave the image or are smaller than min_tag_px, drops whole frames with a probability.
struct FeatureCameraParams {
  double rate_hz = 10.0;            ///< Frame rate [Hz] (the paper's 10 Hz).
  double latency_s = 0.0;           ///< Exposure-to-arrival delay [s].
  double pixel_noise_px = 0.5;      ///< Corner noise, per coordinate, standard deviation [px].
  double min_tag_px = 15.0;         ///< Smallest tag side that is still detected [px].
  double frame_drop_probability = 0.0;
  void validate(std::string_view prefix) const;
};

/// Projects the pad into the camera and returns the detections of one frame.
class FeatureCamera {
 public:
  FeatureCamera(const camera::PinholeParams& cam, const Mat3& R_B_C, const Vec3& p_B_cam_m,
                const FeatureCameraParams& p);
  /// Detections of the pad (deck state d) seen from a UAV at p_W_uav with attitude R_W_B.
  /// Returns false when the frame is dropped.
  bool capture(double t_s, const pad::PadLayout& pad, const DeckState& d, const Vec3& p_W_uav_m,
               const Mat3& R_W_B, std::mt19937_64& rng, pad::CameraFrame& out) const;

 private:
  camera::PinholeCamera cam_;
  Mat3 R_B_C_;
  Vec3 p_B_cam_;
  FeatureCameraParams p_;
};

/// Fault injection (docs/faults.md): a receiver emitting NaN. Every field of the sample but its
/// time becomes NaN.
void poison(stack::ShipNavSample& s);
/// Fault injection: corner 0 of the first detection of the frame becomes (NaN, NaN); a frame
/// without detections is left as it is.
void poison_first_corner(pad::CameraFrame& f);

}  // namespace ffibvs::sim
