#include "sim/world.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "core/error.hpp"
#include "stack/feed.hpp"

namespace ffibvs::sim {

// ---------------------------------------------------------------------------------------------
// Parameters

namespace {

void validate_window(const std::string& key, double t0, double t1) {
  check::finite(key, "t0_s", t0);
  if (!(t1 >= t0 && std::isfinite(t1)))
    throw InvalidParameter(check::join_key(key, "t1_s"), check::fmt(t1), "[t0_s, inf)");
}

void validate_windows(std::string_view prefix, const char* name, const std::vector<TimeWindow>& w) {
  for (std::size_t i = 0; i < w.size(); ++i)
    validate_window(check::join_key(prefix, std::string(name) + "[" + std::to_string(i) + "]"),
                    w[i].t0_s, w[i].t1_s);
}

bool in_any(const std::vector<TimeWindow>& w, double t, const StateEntryTimes& entry) {
  for (const TimeWindow& x : w)
    if (x.contains(t, entry)) return true;
  return false;
}

}  // namespace

void ShipNavParams::validate(std::string_view prefix) const {
  gps.validate(check::join_key(prefix, "gps"));
  check::non_negative(prefix, "heading_noise_rad", heading_noise_rad);
  ins.validate(check::join_key(prefix, "ins"));
  validate_windows(prefix, "dropouts", dropouts);
  validate_windows(prefix, "nan_windows", nan_windows);
}

void LinkParams::validate(std::string_view prefix) const {
  check::closed(prefix, "latency_s", latency_s, 0.0, 10.0);
  check::closed(prefix, "loss_probability", loss_probability, 0.0, 1.0);
}

void UavNavParams::validate(std::string_view prefix) const {
  gps.validate(check::join_key(prefix, "gps"));
  check::non_negative(prefix, "attitude_noise_rad", attitude_noise_rad);
  validate_windows(prefix, "dropouts", dropouts);
}

void CameraSensorParams::validate(std::string_view prefix) const {
  camera.validate(check::join_key(prefix, "camera"));
  for (std::size_t i = 0; i < occlusions.size(); ++i)
    validate_window(check::join_key(prefix, "occlusions[" + std::to_string(i) + "]"),
                    occlusions[i].t0_s, occlusions[i].t1_s);
  validate_windows(prefix, "dropouts", dropouts);
  validate_windows(prefix, "nan_corner_windows", nan_corner_windows);
}

void SuccessCriteria::validate(std::string_view prefix) const {
  check::positive(prefix, "max_error_m", max_error_m);
  check::positive(prefix, "max_vz_rel_mps", max_vz_rel_mps);
}

void WorldParams::validate(std::string_view prefix) const {
  if (ship_model != ShipModel::TableA && ship_model != ShipModel::WavesB && ship_model != ShipModel::RecordedC)
    throw InvalidParameter(check::join_key(prefix, "ship_model"),
                           std::to_string(static_cast<int>(ship_model)), "TableA, WavesB or RecordedC");
  if (ship_model == ShipModel::RecordedC) {
    if (!ship_c)
      throw InvalidParameter(check::join_key(prefix, "ship_c.file"), "none", "a ship track (model C)");
    if (!(ship_c->duration_s() >= timeout_s))
      throw InvalidParameter(check::join_key(prefix, "ship_c.file"),
                             "a track of " + check::fmt(ship_c->duration_s()) + " s",
                             "a track covering timeout_s = " + check::fmt(timeout_s) + " s");
  }
  ship_a.validate(check::join_key(prefix, "ship_a"));
  ship_b.validate(check::join_key(prefix, "ship_b"));
  check::finite(prefix, "p_S_pad_m", p_S_pad_m.norm());
  check::positive(prefix, "deck_half_size_m[0]", deck_half_size_m.x());
  check::positive(prefix, "deck_half_size_m[1]", deck_half_size_m.y());
  check::positive(prefix, "freeboard_m", freeboard_m);
  uav.validate(check::join_key(prefix, "uav"));
  wind.validate(check::join_key(prefix, "wind"));
  check::finite(prefix, "p_start_from_pad_W_m", p_start_from_pad_W_m.norm());
  check::finite(prefix, "start_yaw_rad", start_yaw_rad);
  check::finite(prefix, "v_start_W_mps", v_start_W_mps.norm());
  if (start_state == mission::State::Hold || start_state == mission::State::Rising)
    throw InvalidParameter(check::join_key(prefix, "start_state"), mission::to_string(start_state),
                           "Rendezvous, Ibvs1, Ibvs2, Ibvs3 or Landing");
  ship_nav.validate(check::join_key(prefix, "ship_nav"));
  link.validate(check::join_key(prefix, "link"));
  uav_nav.validate(check::join_key(prefix, "uav_nav"));
  check::closed(prefix, "gps_common_mode_fraction", gps_common_mode_fraction, 0.0, 1.0);
  camera.validate(check::join_key(prefix, "camera"));
  check::open(prefix, "control_rate_hz", control_rate_hz, 0.0, 1000.0);
  check::closed(prefix, "command_latency_s", command_latency_s, 0.0, 10.0);
  check::positive(prefix, "timeout_s", timeout_s);
  cvode.validate(check::join_key(prefix, "cvode"));
  success.validate(check::join_key(prefix, "success"));
}

std::uint64_t stream_seed(std::uint64_t run_seed, RandomStream s) {
  const auto mix = [](std::uint64_t x) {  // splitmix64 finaliser
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
  };
  return mix(mix(run_seed) ^ (static_cast<std::uint64_t>(s) * 0xD1B54A32D192ED03ull));
}

const char* to_string(Termination t) {
  switch (t) {
    case Termination::Touchdown: return "Touchdown";
    case Termination::Sea: return "Sea";
    case Termination::DeckCollision: return "DeckCollision";
    case Termination::Timeout: return "Timeout";
  }
  return "?";
}

bool is_success(const WorldOutcome& o, const SuccessCriteria& c) {
  return o.touchdown && o.td.error_m <= c.max_error_m && std::abs(o.td.vz_rel_mps) <= c.max_vz_rel_mps &&
         (!c.require_landing_state || o.in_landing_state);
}

// ---------------------------------------------------------------------------------------------
// The plant

namespace {

constexpr int kUav = QuadrotorState::kStates;
constexpr int kRoots = 5;  // four legs, then the sea surface

constexpr int kMaxStates = kUav + ShipDynamics::kStates;

/// CVODE integrates the state in scaled units z = scale * y (y in SI), so that one absolute
/// tolerance suits every component: with atol = 1e-3, positions and velocities are held to
/// 1 mm and 1 mm/s, the UAV's angles to 1e-4 rad, the ship's heave to 0.01 mm and its angles
/// to 1e-6 rad per step (see docs/simulator.md).
constexpr std::array<double, kMaxStates> kScale = [] {
  std::array<double, kMaxStates> a{};
  for (double& x : a) x = 1.0;
  a[QuadrotorState::kRoll] = a[QuadrotorState::kPitch] = a[QuadrotorState::kYaw] = 10.0;
  a[kUav + ShipDynamics::kZ] = a[kUav + ShipDynamics::kDofs + ShipDynamics::kZ] = 100.0;
  for (int j : {ShipDynamics::kPhi, ShipDynamics::kTheta}) a[kUav + j] = a[kUav + ShipDynamics::kDofs + j] = 1000.0;
  return a;
}();

/// The CVODE system: UAV states [0, 17), model B ship states [17, 23), scaled by kScale.
struct WorldSystem {
  Quadrotor uav;
  QuadrotorInput input{};
  bool model_b = false;
  TableShipMotion ship_a;
  ShipDynamics ship_b{};            ///< Model B's heave/roll/pitch ODE (states [17, 23)).
  WaveShipKinematics ship_b_kin;    ///< Model B's surge/sway/yaw and its ShipState.
  const RecordedShipMotion* ship_c = nullptr;  ///< Model C when non-null (owned by WorldParams).
  Vec3 p_S_pad = Vec3::Zero();
  double z_sea = 0.0;
  /// Before this time the contact and sea root functions are known to stay positive (a bound on
  /// the closing speed, WorldPlant::Impl::gate_roots), so roots() returns +1 without evaluating
  /// the deck: no sign change is hidden, and the integration path is the same bit for bit.
  double roots_exact_from_s = -std::numeric_limits<double>::infinity();

  int size() const { return model_b ? kMaxStates : kUav; }
  int n_roots() const { return kRoots; }

  /// SI state y from the scaled state z.
  void to_si(const double* z, double* y) const {
    for (int i = 0, n = size(); i < n; ++i) y[i] = z[i] / kScale[static_cast<std::size_t>(i)];
  }
  void to_scaled(const double* y, double* z) const {
    for (int i = 0, n = size(); i < n; ++i) z[i] = y[i] * kScale[static_cast<std::size_t>(i)];
  }

  void rhs(double t, const double* z, double* zdot) const {
    double y[kMaxStates], ydot[kMaxStates];
    to_si(z, y);
    uav.rhs(y, input, ydot);
    if (model_b) ship_b.rhs(t, y + kUav, ydot + kUav);
    to_scaled(ydot, zdot);
  }

  /// Ship state at t from the SI state y (model B: its integrated heave/roll/pitch).
  ShipState ship_state(double t, const double* y) const {
    if (ship_c) return ship_c->state(t);
    if (!model_b) return ship_a.state(t);
    return ship_b_kin.state(t, y + kUav);
  }

  /// Deck pose only (no velocities): what the root functions need. Equal, bit for bit, to the
  /// pose of deck_from_ship(ship_state(t, y), p_S_pad); model A skips the rates' cosines.
  void deck_pose(double t, const double* y, Vec3& p_W_pad, Mat3& R_W_D) const {
    if (!model_b && !ship_c) {
      Vec3 p_W_ship;
      Euler attitude;
      ship_a.pose(t, p_W_ship, attitude);
      deck_pose_from_ship(p_W_ship, attitude, p_S_pad, p_W_pad, R_W_D);
      return;
    }
    const ShipState s = ship_state(t, y);
    deck_pose_from_ship(s.p_W_m, s.attitude_rad, p_S_pad, p_W_pad, R_W_D);
  }

  void roots(double t, const double* z, double* g) const {
    if (t < roots_exact_from_s) {
      for (int i = 0; i < kRoots; ++i) g[i] = 1.0;
      return;
    }
    exact_roots(t, z, g);
  }

  void exact_roots(double t, const double* z, double* g) const {
    double y[kMaxStates];
    to_si(z, y);
    Vec3 p_pad;
    Mat3 R_W_D;
    deck_pose(t, y, p_pad, R_W_D);
    contact_distances(p_pad, R_W_D, y, g);
  }

  /// The root functions for a deck pose and SI state y: each leg's height above the deck plane
  /// along its normal, then the centre's height above the sea [m].
  void contact_distances(const Vec3& p_W_pad, const Mat3& R_W_D, const double* y, double* g) const {
    const Vec3 n_W = R_W_D.col(2);  // deck normal, down into the deck
    const Mat3 R_W_B = rotation_from_euler(Euler{y[QuadrotorState::kRoll], y[QuadrotorState::kPitch],
                                                 y[QuadrotorState::kYaw]});
    const Vec3 p(y[0], y[1], y[2]);
    const auto& legs = uav.params().legs_B_m;
    for (std::size_t i = 0; i < legs.size(); ++i) g[i] = n_W.dot(p_W_pad - (p + R_W_B * legs[i]));
    g[4] = z_sea - p.z();
  }
};

const WorldParams& validated(const WorldParams& p) {
  p.validate("world");
  return p;
}

}  // namespace

TableMotionParams run_ship_a_params(const TableMotionParams& ship_a, std::uint64_t seed) {
  TableMotionParams a = ship_a;
  a.randomize_phases(stream_seed(seed, RandomStream::ShipPhases));
  return a;
}

WaveMotionParams run_ship_b_params(const WaveMotionParams& ship_b, std::uint64_t seed) {
  WaveMotionParams b = ship_b;
  b.waves.seed = stream_seed(seed, RandomStream::Waves);
  return b;
}

struct WorldPlant::Impl {
  WorldParams p;
  TableMotionParams ship_a;
  WaveMotionParams ship_b;
  std::mt19937_64 gust_rng;
  Cvode<WorldSystem> ode;
  TouchdownInfo td{};
  long steps_before = 0, rhs_before = 0;  // CVODE's counters restart at every reinit
  mutable std::array<double, kMaxStates> y_si{};  // SI copy of CVODE's scaled state
  mutable ShipState ship_cache{};  // ship() at t_s(); valid while ship_cached
  mutable bool ship_cached = false;
  mutable DeckState deck_cache{};  // deck() at t_s(); valid while deck_cached
  mutable bool deck_cached = false;
  double legs_radius_m = 0.0;  // farthest leg from the centre of mass (gate_roots)
  // CVodeReInit keeps the last stop time, which then equals the current time and makes an
  // Interpolate call (which sets no new stop time) fail: the first call after a reinit is Exact.
  bool reinitialised = false;

  Impl(const WorldParams& params, std::uint64_t seed)
      : p(validated(params)),
        ship_a(run_ship_a_params(p.ship_a, seed)),
        ship_b(run_ship_b_params(p.ship_b, seed)),
        gust_rng(stream_seed(seed, RandomStream::Gust)),
        ode(make_ode()) {
    for (const Vec3& l : p.uav.legs_B_m) legs_radius_m = std::max(legs_radius_m, l.norm());
    gate_roots();
  }

  /// Sets roots_exact_from_s: how long, from now, no contact or sea root can change sign.
  /// Each g_i is a distance along the deck normal (or to the sea); it cannot close faster than
  ///   |v_uav| + a_uav tau + |v_pad| + a_deck tau + (|omega| + alpha tau) * r
  /// over a window tau <= kWindow_s (two control ticks at 10 Hz), with r the distance from the
  /// pad (the normal's tilt moves the plane by r per radian). The bounds are loose on purpose:
  /// a_deck 20 m/s^2 and alpha 0.5 rad/s^2 are ten times a sea state 6 deck's, and a_uav is the
  /// thrust limit plus gravity plus 10 m/s^2 of drag. Within ~1 m of the deck every root is
  /// evaluated exactly.
  void gate_roots() {
    WorldSystem& s = ode.system();
    s.roots_exact_from_s = -std::numeric_limits<double>::infinity();
    if (!p.root_gating) return;
    constexpr double kWindow_s = 0.2, kMargin_m = 0.05;
    constexpr double kDeckAccel = 20.0, kDeckAngAccel = 0.5, kDragAccel = 10.0;
    const double t0 = ode.t_s();
    const ShipState sh = ship();
    const DeckState d = deck();
    double g[kRoots];
    s.contact_distances(d.p_W_pad_m, d.R_W_D, y(), g);
    const QuadrotorState u = QuadrotorState::unpack(y());
    const double omega = body_rates_from_euler_rates(sh.attitude_rad, sh.euler_rates_radps).norm();
    const double a_uav = s.uav.params().max_specific_thrust() + kGravity + kDragAccel;
    const double v_uav = u.v_W_mps.norm() + a_uav * kWindow_s;
    const double v_pad = d.v_W_pad_mps.norm() + kDeckAccel * kWindow_s;
    const double r = (u.p_W_m - d.p_W_pad_m).norm() + legs_radius_m + (v_uav + v_pad) * kWindow_s;
    const double rate_legs = v_uav + v_pad + (omega + kDeckAngAccel * kWindow_s) * r;
    double tau = kWindow_s;
    for (int i = 0; i < 4; ++i) tau = std::min(tau, (g[i] - kMargin_m) / rate_legs);
    tau = std::min(tau, (g[4] - kMargin_m) / v_uav);
    if (tau > 0.0) s.roots_exact_from_s = t0 + tau;
  }

  Cvode<WorldSystem> make_ode() {
    WorldSystem sys{.uav = Quadrotor(p.uav, p.wind),
                    .input = QuadrotorInput{},
                    .model_b = p.ship_model == ShipModel::WavesB,
                    .ship_a = TableShipMotion(ship_a),
                    .ship_b = ShipDynamics{},
                    .ship_b_kin = WaveShipKinematics(ship_b),
                    .ship_c = p.ship_model == ShipModel::RecordedC ? p.ship_c.get() : nullptr,
                    .p_S_pad = p.p_S_pad_m};
    std::vector<double> y0(static_cast<std::size_t>(sys.size()), 0.0);
    if (sys.model_b) {
      const WaveShipMotion w(ship_b);  // builds the sea, the dynamics and the surge/sway/yaw phases
      sys.ship_b = w.dynamics();
      sys.ship_b_kin = w.kinematics();
      const auto ys = w.integrator().y();
      std::copy(ys.begin(), ys.end(), y0.begin() + kUav);
    }
    // Sea surface: the pad's mean height (motion centre mean + lever arm) plus the freeboard.
    const Vec3 p0 = sys.ship_c ? sys.ship_c->mean_p_W_m() : sys.model_b ? ship_b.p0_W_m : ship_a.p0_W_m;
    sys.z_sea = p0.z() + p.p_S_pad_m.z() + p.freeboard_m;
    const DeckState d0 = deck_from_ship(sys.ship_state(0.0, y0.data()), p.p_S_pad_m);
    QuadrotorState q = sys.uav.trim(d0.p_W_pad_m + p.p_start_from_pad_W_m, p.v_start_W_mps, p.start_yaw_rad);
    q.gust_W_mps = sys.uav.draw_stationary_gust(gust_rng);
    q.pack(y0.data());
    sys.input.command_W.head<3>() = p.v_start_W_mps;
    std::vector<double> z0(y0.size());
    sys.to_scaled(y0.data(), z0.data());
    Cvode<WorldSystem> made(std::move(sys), z0, 0.0, p.cvode);
    // Only falling crossings are events (a leg going below the deck plane, the centre below the
    // sea); a rising one was never a contact. Far from the pad the infinite deck plane can sweep
    // through the UAV upwards with a g that round-off holds at exactly 0, which CVODE refused
    // after reporting it (paper_ss4 seed 9957).
    const std::array<int, kRoots> falling{-1, -1, -1, -1, -1};
    made.set_root_directions(falling);
    return made;
  }

  const WorldSystem& sys() const { return ode.system(); }
  /// SI state at t_s().
  const double* y() const {
    sys().to_si(ode.y().data(), y_si.data());
    return y_si.data();
  }
  /// Ship state at t_s(), computed once per plant time (sensors, the root gate and the loop all
  /// ask for it at the same instant; model A's 18 sinusoids dominate the cost).
  ShipState ship() const {
    if (!ship_cached) {
      ship_cache = sys().ship_state(ode.t_s(), y());
      ship_cached = true;
    }
    return ship_cache;
  }
  DeckState deck() const {
    if (!deck_cached) {
      deck_cache = deck_from_ship(ship(), p.p_S_pad_m);
      deck_cached = true;
    }
    return deck_cache;
  }

  bool over_deck(const Vec3& p_D) const {
    return std::abs(p_D.x()) <= p.deck_half_size_m.x() && std::abs(p_D.y()) <= p.deck_half_size_m.y();
  }

  Vec3 leg_D(std::size_t i, const DeckState& d) const {
    return d.R_W_D.transpose() * (sys().uav.leg_W_m(y(), i) - d.p_W_pad_m);
  }

  void fill_touchdown(int leg) {
    const ShipState s = ship();
    const DeckState d = deck();
    const QuadrotorState u = QuadrotorState::unpack(y());
    td = TouchdownInfo{};
    td.t_s = ode.t_s();
    td.leg = leg;
    td.p_D_m = d.R_W_D.transpose() * (u.p_W_m - d.p_W_pad_m);
    td.touchdown_D_m = td.p_D_m.head<2>();
    td.error_m = td.touchdown_D_m.norm();
    // Velocity of the deck point below the UAV centre (rigid deck: v_pad + omega x r).
    const Vec3 r_W = d.R_W_D * Vec3(td.p_D_m.x(), td.p_D_m.y(), 0.0);
    const Vec3 omega_W = d.R_W_D * body_rates_from_euler_rates(s.attitude_rad, s.euler_rates_radps);
    const Vec3 v_deck = d.v_W_pad_mps + omega_W.cross(r_W);
    td.vz_rel_mps = u.v_W_mps.z() - v_deck.z();
    td.v_rel_D_mps = d.R_W_D.transpose() * (u.v_W_mps - v_deck);
    td.deck_attitude_rad = d.attitude_rad;
    td.uav_attitude_rad = Euler{u.attitude_rad.roll, u.attitude_rad.pitch, wrap_pi(u.attitude_rad.yaw)};
  }

  PlantEvent advance_to(double t, StopMode mode) {
    if (reinitialised && t > ode.t_s()) {
      mode = StopMode::Exact;
      reinitialised = false;
    }
    bool rearmed = false;
    for (;;) {
      ship_cached = deck_cached = false;
      AdvanceResult r;
      try {
        r = ode.advance_to(t, mode);
      } catch (const CvodeError& e) {
        // CVODE's check on restarting after a root (cvRcheck2) refuses a root function that
        // round-off keeps at exactly 0 at and just after the root it stopped at: a leg crossing
        // the deck's *plane* far outside the deck (not a contact; 8 in 10^5 paper_ss4 runs, at
        // t < 0.13 s). Re-initialising at the same (t, y) re-arms the search: the initial check
        // (cvRcheck1) masks a g that is zero at t0 until it moves away. Only a run that would
        // otherwise have stopped with this error takes this path (every other run is unchanged
        // bit for bit); a second failure in a row is thrown.
        if (e.flag_name() != "CV_ILL_INPUT" || rearmed) throw;
        rearmed = true;
        const std::vector<double> y0(ode.y().begin(), ode.y().end());
        ode.reinit(ode.t_s(), y0);
        continue;
      }
      rearmed = false;
      if (!r.root_found) return PlantEvent::None;
      const auto found = ode.roots_found();
      if (found[4] < 0) return PlantEvent::Sea;
      const DeckState d = deck();
      for (std::size_t i = 0; i < 4; ++i)
        if (found[i] < 0 && over_deck(leg_D(i, d))) {
          fill_touchdown(static_cast<int>(i));
          return PlantEvent::Touchdown;
        }
      // A crossing outside the deck area, or upward: not a contact, go on.
    }
  }
};

WorldPlant::WorldPlant(const WorldParams& params, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(params, seed)) {}
WorldPlant::~WorldPlant() = default;
WorldPlant::WorldPlant(WorldPlant&&) noexcept = default;
WorldPlant& WorldPlant::operator=(WorldPlant&&) noexcept = default;

PlantEvent WorldPlant::advance_to(double t_s, StopMode mode) { return impl_->advance_to(t_s, mode); }
void WorldPlant::set_input(const QuadrotorInput& u) {
  impl_->ode.system().input = u;
  impl_->steps_before += impl_->ode.num_steps();
  impl_->rhs_before += impl_->ode.num_rhs_evals();
  impl_->ode.reinit(impl_->ode.t_s(), impl_->ode.y());
  impl_->reinitialised = true;
  impl_->gate_roots();
}
const QuadrotorInput& WorldPlant::input() const { return impl_->sys().input; }
double WorldPlant::t_s() const { return impl_->ode.t_s(); }
const double* WorldPlant::y() const { return impl_->y(); }
QuadrotorState WorldPlant::uav() const { return QuadrotorState::unpack(y()); }
ShipState WorldPlant::ship() const { return impl_->ship(); }
DeckState WorldPlant::deck() const { return impl_->deck(); }
double WorldPlant::leg_height_m(std::size_t i) const {
  const DeckState d = deck();
  return -d.R_W_D.col(2).dot(impl_->sys().uav.leg_W_m(y(), i) - d.p_W_pad_m);
}
Vec3 WorldPlant::leg_D_m(std::size_t i) const { return impl_->leg_D(i, deck()); }
bool WorldPlant::over_deck(const Vec3& p_D_m) const { return impl_->over_deck(p_D_m); }
const TouchdownInfo& WorldPlant::touchdown() const { return impl_->td; }
Vec3 WorldPlant::draw_gust_input() { return impl_->sys().uav.draw_gust_input(impl_->gust_rng); }
double WorldPlant::sea_z_W_m() const { return impl_->sys().z_sea; }
const Quadrotor& WorldPlant::quadrotor() const { return impl_->sys().uav; }
const WorldParams& WorldPlant::params() const { return impl_->p; }
const TableMotionParams& WorldPlant::ship_a_params() const { return impl_->ship_a; }
const WaveMotionParams& WorldPlant::ship_b_params() const { return impl_->ship_b; }
long WorldPlant::num_steps() const { return impl_->steps_before + impl_->ode.num_steps(); }
long WorldPlant::num_rhs_evals() const { return impl_->rhs_before + impl_->ode.num_rhs_evals(); }

// ---------------------------------------------------------------------------------------------
// The closed loop

namespace {

/// Fixed-capacity FIFO (storage allocated once).
template <class T>
class Fifo {
 public:
  explicit Fifo(std::size_t capacity) : buf_(std::max<std::size_t>(capacity, 1)) {}
  bool empty() const { return n_ == 0; }
  const T& front() const { return buf_[head_]; }
  T& push_slot() {  // the slot to fill; counts as pushed
    if (n_ == buf_.size()) throw std::logic_error("world: measurement queue overflow");
    T& s = buf_[(head_ + n_) % buf_.size()];
    ++n_;
    return s;
  }
  void pop() {
    head_ = (head_ + 1) % buf_.size();
    --n_;
  }

 private:
  std::vector<T> buf_;
  std::size_t head_ = 0, n_ = 0;
};

/// The common part of the two receivers' GPS errors (sensors.hpp).
using CommonModeGps = CommonGpsError;

constexpr double kInf = std::numeric_limits<double>::infinity();

std::size_t queue_capacity(double latency_s, double rate_hz, double control_rate_hz) {
  return static_cast<std::size_t>(std::ceil((latency_s + 2.0 / control_rate_hz) * rate_hz)) + 4;
}

class ClosedLoop {
 public:
  ClosedLoop(const stack::StackParams& sp, const WorldParams& wp, std::uint64_t seed, WorldRecord* rec)
      : p_(validated(wp)),
        seed_(seed),
        rec_(rec),
        plant_(p_, seed),
        stack_(sp),
        camera_(stack_.params().camera, R_body_cam_down(), stack_.params().p_B_cam_m, p_.camera.camera),
        rng_link_(stream_seed(seed, RandomStream::Link)),
        rng_cam_(stream_seed(seed, RandomStream::Camera)),
        ship_gps_(p_.ship_nav.gps, p_.ship_nav.heading_noise_rad, p_.gps_common_mode_fraction,
                  stream_seed(seed, RandomStream::ShipGps), p_.ship_nav.ins,
                  stream_seed(seed, RandomStream::ShipIns)),
        uav_gps_(p_.uav_nav.gps, p_.uav_nav.attitude_noise_rad, p_.gps_common_mode_fraction,
                 stream_seed(seed, RandomStream::UavGps)),
        common_(p_.uav_nav.gps, stream_seed(seed, RandomStream::CommonGps)),
        q_ship_(queue_capacity(p_.ship_nav.gps.latency_s + p_.link.latency_s, p_.ship_nav.gps.rate_hz,
                               p_.control_rate_hz)),
        q_uav_(queue_capacity(p_.uav_nav.gps.latency_s, p_.uav_nav.gps.rate_hz, p_.control_rate_hz)),
        q_cam_(queue_capacity(p_.camera.camera.latency_s, p_.camera.camera.rate_hz, p_.control_rate_hz)),
        q_cmd_(queue_capacity(p_.command_latency_s, p_.control_rate_hz, p_.control_rate_hz)) {
    if (p_.start_state != mission::State::Rendezvous) stack_.start_in(0.0, p_.start_state);
    state_ = p_.start_state;
    entry_.fill(kInf);
    entry_[static_cast<std::size_t>(state_)] = 0.0;
    out_.visited_states = 1u << static_cast<unsigned>(state_);
    if (rec_) {
      const double T = p_.timeout_s;
      const auto n = [T](double rate) { return static_cast<std::size_t>(std::ceil(T * rate)) + 2; };
      rec_->ticks.clear();
      rec_->ship_nav.clear();
      rec_->uav_nav.clear();
      rec_->camera.clear();
      rec_->transitions.clear();
      rec_->ticks.reserve(n(p_.control_rate_hz));
      rec_->ship_nav.reserve(n(p_.ship_nav.gps.rate_hz));
      rec_->uav_nav.reserve(n(p_.uav_nav.gps.rate_hz));
      rec_->camera.reserve(n(p_.camera.camera.rate_hz));
      rec_->transitions.reserve(n(p_.control_rate_hz) + 1);
      rec_->transitions.push_back({0.0, state_, mission::Reason::Start});
    }
  }

  WorldOutcome run();

 private:
  void sample_ship(double t);
  void sample_uav(double t);
  void sample_camera(double t);
  void tick(double t);
  void deliver(double t);
  bool deck_collision() const;
  void finish(WorldOutcome& o, Termination why);

  const WorldParams& p_;
  std::uint64_t seed_;
  WorldRecord* rec_;
  WorldPlant plant_;
  stack::LandingStack stack_;
  FeatureCamera camera_;
  std::mt19937_64 rng_link_, rng_cam_;
  ShipNavSensor ship_gps_;
  UavNavSensor uav_gps_;
  CommonModeGps common_;
  std::uniform_real_distribution<double> u01_{0.0, 1.0};
  Fifo<stack::Received<stack::ShipNavSample>> q_ship_;
  Fifo<stack::Received<stack::UavNavSample>> q_uav_;
  Fifo<stack::Received<stack::CameraFrame>> q_cam_;
  Fifo<stack::Received<Vec4>> q_cmd_;
  pad::CameraFrame frame_{};
  mission::State state_ = mission::State::Rendezvous;
  StateEntryTimes entry_{};  // first entry into each state (fault windows with a trigger)
  WorldOutcome out_{};
};

void ClosedLoop::sample_ship(double t) {
  // Every draw is made whether or not the sample survives (the stream stays aligned in time).
  const stack::ShipNavSample m = ship_gps_.sample(t, plant_.deck(), common_);
  const bool lost = u01_(rng_link_) < p_.link.loss_probability;
  if (lost || in_any(p_.ship_nav.dropouts, t, entry_)) return;
  auto& slot = q_ship_.push_slot();
  slot.t_rx_s = t + p_.ship_nav.gps.latency_s + p_.link.latency_s;
  slot.m = m;
  if (in_any(p_.ship_nav.nan_windows, t, entry_)) poison(slot.m);
}

void ClosedLoop::sample_uav(double t) {
  const QuadrotorState u = plant_.uav();
  const stack::UavNavSample m = uav_gps_.sample(t, u.p_W_m, u.v_W_mps, u.attitude_rad, common_);
  if (in_any(p_.uav_nav.dropouts, t, entry_)) return;
  auto& slot = q_uav_.push_slot();
  slot.t_rx_s = t + p_.uav_nav.gps.latency_s;
  slot.m = m;
}

void ClosedLoop::sample_camera(double t) {
  const QuadrotorState u = plant_.uav();
  const Mat3 R_W_B = stack_.params().mount == stack::CameraMount::GimbalLevel
                         ? rot_z(u.attitude_rad.yaw)
                         : rotation_from_euler(u.attitude_rad);
  if (!camera_.capture(t, stack_.params().pad, plant_.deck(), u.p_W_m, R_W_B, rng_cam_, frame_)) return;
  if (p_.camera.frame_hook) {  // the image-level camera in place of the ideal features
    const CameraView view{t, u.p_W_m + R_W_B * stack_.params().p_B_cam_m, R_W_B * R_body_cam_down(), plant_.deck()};
    p_.camera.frame_hook(view, rng_cam_, frame_);
    frame_.t_s = t;
  }
  if (!p_.camera.occlusions.empty()) {
    int w = 0;
    for (int i = 0; i < frame_.count; ++i) {
      const auto& det = frame_.detections[static_cast<std::size_t>(i)];
      bool hidden = false;
      for (const TagOcclusion& o : p_.camera.occlusions)
        if ((o.tag_id < 0 || o.tag_id == det.id) && o.window().contains(t, entry_)) hidden = true;
      if (!hidden) frame_.detections[static_cast<std::size_t>(w++)] = det;
    }
    frame_.count = w;
  }
  if (in_any(p_.camera.dropouts, t, entry_)) return;  // camera lost (drawn all the same, above)
  if (in_any(p_.camera.nan_corner_windows, t, entry_)) poison_first_corner(frame_);
  auto& slot = q_cam_.push_slot();
  slot.t_rx_s = t + p_.camera.camera.latency_s;
  slot.m = frame_;
}

void ClosedLoop::deliver(double t) {
  // The delivery rule shared with replay (stack/feed.hpp): arrival order; ties ship, camera, UAV.
  stack::feed_due(
      t, q_ship_, q_uav_, q_cam_, [](const auto& x) { return x.t_rx_s; },
      stack::Overloaded{
          [&](const stack::Received<stack::ShipNavSample>& x) {
            stack_.add(x.m);
            if (rec_) rec_->ship_nav.push_back({t, x.t_rx_s, x.m});
            ++out_.ship_samples_delivered;
          },
          [&](const stack::Received<stack::UavNavSample>& x) {
            stack_.add(x.m);
            if (rec_) rec_->uav_nav.push_back({t, x.t_rx_s, x.m});
            ++out_.uav_samples_delivered;
          },
          [&](const stack::Received<stack::CameraFrame>& x) {
            stack_.add(x.m);
            if (rec_) rec_->camera.push_back({t, x.t_rx_s, x.m});
            ++out_.frames_delivered;
          }});
}

void ClosedLoop::tick(double t) {
  deliver(t);
  const stack::StackStep st = stack_.step(t);
  ++out_.ticks;
  if (!st.command_W.allFinite()) ++out_.nonfinite_commands;
  if (st.terminal_active) {
    out_.commits += st.terminal.committed_now;
    out_.wave_offs += st.terminal.waved_off_now;
  }
  if (st.mission.state != state_) {
    state_ = st.mission.state;
    out_.visited_states |= 1u << static_cast<unsigned>(state_);
    double& t_entry = entry_[static_cast<std::size_t>(state_)];
    if (t_entry == kInf) t_entry = t;
    ++out_.transitions;
    if (state_ == mission::State::Hold) ++out_.holds;
    if (state_ == mission::State::Rising) ++out_.risings;
    if (st.mission.reset) ++out_.resets;
    if (state_ == mission::State::Landing && out_.t_landing_state_s < 0.0) out_.t_landing_state_s = t;
    if (rec_) rec_->transitions.push_back({t, state_, st.mission.reason});
  }
  if (rec_) {
    TickRecord r;
    r.t_s = t;
    r.ship = plant_.ship();
    r.deck = plant_.deck();
    r.uav = plant_.uav();
    r.wind_W_mps = plant_.quadrotor().wind_W_mps(plant_.y());
    r.step = st;
    rec_->ticks.push_back(r);
  }
  auto& slot = q_cmd_.push_slot();
  slot.t_rx_s = t + p_.command_latency_s;
  slot.m = st.command_W;
}

bool ClosedLoop::deck_collision() const {
  const DeckState d = plant_.deck();
  const double* y = plant_.y();
  for (std::size_t i = 0; i < 4; ++i) {
    const Vec3 r_D = d.R_W_D.transpose() * (plant_.quadrotor().leg_W_m(y, i) - d.p_W_pad_m);
    if (r_D.z() > 0.0 && plant_.over_deck(r_D)) return true;  // below the deck plane, over the deck
  }
  return false;
}

void ClosedLoop::finish(WorldOutcome& o, Termination why) {
  o.seed = seed_;
  o.termination = why;
  o.t_end_s = plant_.t_s();
  o.touchdown = why == Termination::Touchdown;
  if (o.touchdown) o.td = plant_.touchdown();
  o.state_at_end = state_;
  o.first_entry_s = entry_;
  o.in_landing_state = o.touchdown && state_ == mission::State::Landing;
  o.cvode_steps = plant_.num_steps();
  o.rhs_evals = plant_.num_rhs_evals();
  o.success = is_success(o, p_.success);
}

WorldOutcome ClosedLoop::run() {
  const auto at = [](long n, double rate) { return static_cast<double>(n) / rate; };
  long k_ctrl = 0, n_ship = 0, n_uav = 0, n_cam = 0, n_gust = 0;
  const double T = p_.timeout_s;
  for (;;) {
    const double t_ctrl = at(k_ctrl, p_.control_rate_hz);
    const double t_ship = at(n_ship, p_.ship_nav.gps.rate_hz);
    const double t_uav = at(n_uav, p_.uav_nav.gps.rate_hz);
    const double t_cam = at(n_cam, p_.camera.camera.rate_hz);
    const double t_gust = at(n_gust, p_.wind.gust_update_rate_hz);
    const double t_cmd = q_cmd_.empty() ? kInf : q_cmd_.front().t_rx_s;
    const double t = std::min({t_ctrl, t_ship, t_uav, t_cam, t_gust, t_cmd, T});
    // The input jumps at gust updates and command arrivals: CVODE must stop exactly there.
    // Commands reach the vehicle by the stack's delivery rule (stack::is_due).
    const bool jump = t_gust == t || stack::is_due(t_cmd, t) || (t_ctrl == t && p_.command_latency_s == 0.0);
    if (t > plant_.t_s()) {
      const PlantEvent ev = plant_.advance_to(t, jump ? StopMode::Exact : StopMode::Interpolate);
      if (ev != PlantEvent::None) {
        finish(out_, ev == PlantEvent::Touchdown ? Termination::Touchdown : Termination::Sea);
        return out_;
      }
    }
    // Event order at t: sensors sampled, measurements delivered, stack stepped, inputs applied.
    if (t_ship == t) sample_ship(t), ++n_ship;
    if (t_uav == t) sample_uav(t), ++n_uav;
    if (t_cam == t) sample_camera(t), ++n_cam;
    const bool is_tick = t_ctrl == t;
    if (is_tick) tick(t), ++k_ctrl;
    bool changed = false;
    QuadrotorInput u = plant_.input();
    if (t_gust == t) {
      u.gust_input_W_mps = plant_.draw_gust_input();
      ++n_gust;
      changed = true;
    }
    while (!q_cmd_.empty() && stack::is_due(q_cmd_.front().t_rx_s, t)) {
      u.command_W = q_cmd_.front().m;
      q_cmd_.pop();
      changed = true;
    }
    if (changed) plant_.set_input(u);
    if (is_tick && deck_collision()) {
      finish(out_, Termination::DeckCollision);
      return out_;
    }
    if (t >= T) {
      finish(out_, Termination::Timeout);
      return out_;
    }
  }
}

}  // namespace

WorldOutcome run_world(const stack::StackParams& stack_params, const WorldParams& params,
                       std::uint64_t seed, WorldRecord* record) {
  ClosedLoop loop(stack_params, params, seed, record);
  return loop.run();
}

}  // namespace ffibvs::sim
