#pragma once
/// \file deck_estimator.hpp
/// Ours: the pad's full motion relative to the UAV, now and seconds ahead. One estimator for the
/// simulator and replay (the landing stack owns it), pure: time is an argument, no I/O, no heap
/// allocation per step. docs/deck-motion.md explains the model and the choices.
///
///   DeckEstimator est(params);
///   est.add(ship_nav);  est.add(uav_nav);  est.add(pad_fix);   // any time, in arrival order
///   DeckEstimate e = est.step(t);                               // at the control rate
///   DeckForecast f = est.forecast(2.0);                         // t + 2 s, after step(t)
///
/// Inside:
///  - a UavDeadReckoner (the UAV's position from its velocity: smooth where its GPS wanders);
///  - a RelativeTrackFilter<3, 2> for north and east and a RelativeTrackFilter<3, 1> for down:
///    the pad's position and three derivatives, with the ship and UAV receivers' slow errors and
///    the dead-reckoning error as states; fed by the ship GPS/INS (position, velocity), the UAV GPS
///    position and the camera's pad fix (relative to the UAV);
///  - a DerivativeChainKF<3, 2> on the deck's roll and pitch, fed by the ship INS/MRU's attitude
///    (when the log has it) and by the camera's deck attitude;
///  - ArForecasters of the pad's heave displacement (the integral of its estimated down rate) and
///    of the deck's roll and pitch.
/// Measurements are buffered at add() and applied at the next step(t) whose t is >= their time of
/// validity, back-dated to it (the filters' F(t_m - t)); a sample with any non-finite field is
/// rejected (counted), except that the ship sample's attitude may be absent (NaN).

#include <array>
#include <cstdint>
#include <limits>
#include <string_view>

#include "core/frames.hpp"
#include "estimation/deck/ar_forecaster.hpp"
#include "estimation/deck/dead_reckoning.hpp"
#include "estimation/deck/relative_track_filter.hpp"
#include "estimation/derivative_chain_kf.hpp"

namespace ffibvs::estimation {

/// The ship's GPS/INS at the pad: position, velocity (W), and, from an INS/MRU, the deck's roll and
/// pitch (NaN when the receiver gives none). The time and the north/east position and velocity
/// must be finite (else the sample is rejected); a NaN down position or down velocity (a receiver
/// without altitude, e.g. an RMC-only NMEA epoch) only skips that part of the down channel.
struct DeckShipSample {
  double t_s = 0.0;                 ///< time of validity [s]
  Vec3 p_W_m = Vec3::Zero();        ///< pad position [m]; down may be NaN (not available)
  Vec3 v_W_mps = Vec3::Zero();      ///< pad velocity [m/s]; down may be NaN (not available)
  double roll_rad = std::numeric_limits<double>::quiet_NaN();   ///< deck roll (D in W) [rad]
  double pitch_rad = std::numeric_limits<double>::quiet_NaN();  ///< deck pitch [rad]
};

/// The UAV's navigation solution.
struct DeckUavSample {
  double t_s = 0.0;
  Vec3 p_W_m = Vec3::Zero();    ///< GPS position [m]
  Vec3 v_W_mps = Vec3::Zero();  ///< velocity [m/s]
};

/// The camera's fix of the pad (from its pose, pad_pose.hpp, turned into W with the UAV's attitude).
struct DeckCameraFix {
  double t_s = 0.0;                      ///< exposure time [s]
  Vec3 p_W_pad_from_uav_m = Vec3::Zero();///< pad centre minus the UAV's centre of mass, in W [m]
  Vec3 var_W_m2 = Vec3::Zero();          ///< variance of each component [m^2] (> 0)
  bool has_attitude = false;             ///< the deck's roll and pitch below are measured
  double roll_rad = 0.0, pitch_rad = 0.0;///< deck roll and pitch (D in W) [rad]
  double var_attitude_rad2 = 0.0;        ///< variance of each [rad^2] (> 0 when has_attitude)
};

/// Tuning of the deck attitude channel (roll and pitch share the model).  Keys <prefix>.<field>.
struct DeckAttitudeParams {
  double q_psd = 50.0;               ///< PSD of the white noise on the 4th derivative [rad^2/s^7] >= 0
  double r_ins_rad2 = 3.0e-6;        ///< INS/MRU roll/pitch variance [rad^2] > 0 (0.1 deg)
  double init_var_rad2 = 0.1;        ///< prior of the angle [rad^2] > 0
  double init_rate_var = 0.1;        ///< prior of every derivative > 0
  double gate_nis = 0.0;             ///< chi-square gate (0 or inf: none) >= 0
  void validate(std::string_view prefix) const;
};

/// Every setting of the deck estimator.  Config keys: <prefix>.<member>.<field>.
struct DeckEstimatorParams {
  RelativeTrackParams horizontal = horizontal_defaults();  ///< north, east
  RelativeTrackParams vertical = vertical_defaults();      ///< down
  DeckAttitudeParams attitude{};
  ArForecasterParams height_forecast{};     ///< of the pad's down position
  ArForecasterParams attitude_forecast{};   ///< of the deck's roll and pitch
  double ship_timeout_s = 1.0;     ///< the ship GPS/INS is live this long after its last sample [s] > 0
  double camera_timeout_s = 1.0;   ///< the camera fix likewise [s] > 0
  double ins_timeout_s = 1.0;      ///< the INS attitude likewise [s] > 0
  /// The estimate is valid once the pad's horizontal position is known to this standard deviation [m] > 0.
  double valid_sigma_m = 50.0;

  static RelativeTrackParams horizontal_defaults();
  static RelativeTrackParams vertical_defaults();
  void validate(std::string_view prefix) const;
};

/// What one source did at a step.
struct DeckSourceStatus {
  bool live = false;     ///< accepted a measurement within its timeout
  /// Age of the newest accepted measurement: step time minus its time of validity [s] (+inf:
  /// none yet; the ship's counts only once the pad is known).
  double age_s = std::numeric_limits<double>::infinity();
  bool updated = false;  ///< applied one at this step
  double nis = std::numeric_limits<double>::quiet_NaN();  ///< of this step's update(s), summed
  int nis_dof = 0;
};

/// The estimate after a step (W: NED).
struct DeckEstimate {
  double t_s = 0.0;
  bool valid = false;            ///< the pad's position is known (DeckEstimatorParams::valid_sigma_m)
  // Horizontal.
  Vec2 p_pad_NE_m = Vec2::Zero();      ///< pad centre, north and east [m]
  Vec2 v_pad_NE_mps = Vec2::Zero();    ///< pad velocity over ground [m/s]
  Vec2 a_pad_NE_mps2 = Vec2::Zero();   ///< pad acceleration [m/s^2]
  double var_p_NE_m2 = 0.0, var_v_NE_m2s2 = 0.0, cov_pv_NE_m2s = 0.0;  ///< per axis (shared)
  Vec2 pad_from_uav_NE_m = Vec2::Zero();  ///< pad relative to the UAV's true position [m]
  double var_pad_from_uav_NE_m2 = 0.0;
  // Vertical.
  double d_pad_m = 0.0, vd_pad_mps = 0.0, ad_pad_mps2 = 0.0;  ///< pad down position, rate, accel
  double var_d_m2 = 0.0, var_vd_m2s2 = 0.0;
  double height_m = 0.0;        ///< UAV centre of mass above the pad (pad down - UAV down) [m]
  double var_height_m2 = 0.0;
  // Attitude.
  /// The deck attitude is measured: an INS sample within ins_timeout_s or a camera deck attitude
  /// within camera_timeout_s (the fields below then hold the filter's estimate; otherwise the
  /// last one, and the attitude forecasters are told of a gap).
  bool attitude_valid = false;
  double roll_rad = 0.0, pitch_rad = 0.0, roll_rate_radps = 0.0, pitch_rate_radps = 0.0;
  double var_attitude_rad2 = 0.0, var_attitude_rate = 0.0;  ///< per angle (shared)
  // Sources.
  DeckSourceStatus ship, camera, ins, uav;
};

/// The forecast at t + h of the pad's vertical motion and the deck's attitude.
struct DeckForecast {
  bool valid = false;        ///< the forecasters are ready and h is within their horizon
  double h_s = 0.0;
  double d_pad_m = 0.0;      ///< pad down position [m]
  double sigma_d_m = 0.0;    ///< its standard deviation (now-estimate + forecast) [m]
  double vd_pad_mps = 0.0;   ///< pad down velocity [m/s]
  double sigma_vd_mps = 0.0;
  bool attitude_valid = false;
  double roll_rad = 0.0, pitch_rad = 0.0, sigma_attitude_rad = 0.0;
};

/// Counts of rejected inputs since construction.
struct DeckCounters {
  std::uint64_t ship = 0, uav = 0, camera = 0;           ///< accepted at add()
  std::uint64_t rejected = 0;                            ///< non-finite or out of order
  std::uint64_t gated = 0;                               ///< rejected by an NIS gate
};

/// The deck-motion estimator (see the file comment).
class DeckEstimator {
 public:
  using Horizontal = RelativeTrackFilter<3, 2>;
  using Vertical = RelativeTrackFilter<3, 1>;
  using Attitude = DerivativeChainKF<3, 2>;
  static constexpr int kQueue = 8;  ///< buffered measurements per source between steps

  /// Validates params (key prefix "estimator.deck").
  explicit DeckEstimator(const DeckEstimatorParams& params = {});

  void add(const DeckShipSample& s);
  void add(const DeckUavSample& s);
  void add(const DeckCameraFix& f);

  /// Applies what is due and advances to t_s [s] (non-decreasing; throws std::invalid_argument
  /// otherwise); returns the estimate and keeps it for forecast().
  DeckEstimate step(double t_s);
  /// The forecast at the last step's t + h_s (0 <= h_s <= the forecasters' horizon).
  DeckForecast forecast(double h_s) const;

  const DeckEstimate& last() const { return est_; }
  const DeckEstimatorParams& params() const { return p_; }
  const DeckCounters& counters() const { return counters_; }
  const UavDeadReckoner& dead_reckoner() const { return dr_; }
  const Horizontal& horizontal() const { return h_; }
  const Vertical& vertical() const { return v_; }

 private:
  template <class T>
  struct Queue {
    std::array<T, kQueue> items{};
    int n = 0;
    void push(const T& x) {
      if (n == kQueue) {  // keep the newest
        for (int i = 1; i < kQueue; ++i) items[static_cast<std::size_t>(i - 1)] = items[static_cast<std::size_t>(i)];
        --n;
      }
      items[static_cast<std::size_t>(n++)] = x;
    }
  };
  void apply_ship(const DeckShipSample& s);
  void apply_uav(const DeckUavSample& s);
  void apply_camera(const DeckCameraFix& f);
  void attitude_update(double t_m, double roll, double pitch, double var, DeckSourceStatus& st);
  void count(DeckSourceStatus& st, const UpdateResult& r);
  void fill_estimate(double t_s);

  DeckEstimatorParams p_;
  UavDeadReckoner dr_;
  Horizontal h_;
  Vertical v_;
  Attitude att_;
  ArForecaster fc_height_, fc_roll_, fc_pitch_;
  Queue<DeckShipSample> q_ship_;
  Queue<DeckUavSample> q_uav_;
  Queue<DeckCameraFix> q_cam_;
  bool started_ = false, have_pad_ = false, have_attitude_ = false;
  bool att_started_ = false;
  double t_ = 0.0, t_att_ = 0.0;
  double t_ship_ = -std::numeric_limits<double>::infinity();
  double t_cam_ = -std::numeric_limits<double>::infinity();
  double t_ins_ = -std::numeric_limits<double>::infinity();
  double t_cam_att_ = -std::numeric_limits<double>::infinity();  // last camera deck attitude
  double t_uav_ = -std::numeric_limits<double>::infinity();
  DeckEstimate est_{};
  DeckCounters counters_{};
  bool have_heave_ = false, heave_gap_ = false;
  double heave_int_m_ = 0.0, t_heave_ = 0.0, vd_prev_ = 0.0;  // integral of the heave rate
};

}  // namespace ffibvs::estimation
