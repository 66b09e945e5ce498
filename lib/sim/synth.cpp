#include "sim/synth.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

#include "core/error.hpp"

namespace ffibvs::sim {

void SynthParams::validate(std::string_view prefix) const {
  check::open(prefix, "duration_s", duration_s, 0.0, 1e7);
  check::open(prefix, "truth_rate_hz", truth_rate_hz, 0.0, 1000.0);
}

namespace {

constexpr double kDeliveryTolerance_s = 1e-9;  // as the world's

/// The ship in one of the three models, advanced in non-decreasing time.
class Ship {
 public:
  Ship(const WorldParams& w, std::uint64_t seed) : model_(w.ship_model), recorded_(w.ship_c.get()) {
    if (model_ == ShipModel::TableA) {
      TableMotionParams a = w.ship_a;
      a.randomize_phases(stream_seed(seed, RandomStream::ShipPhases));
      table_.emplace(a);
    } else if (model_ == ShipModel::WavesB) {
      WaveMotionParams b = w.ship_b;
      b.waves.seed = stream_seed(seed, RandomStream::Waves);
      waves_.emplace(b);
    }
  }
  ShipState state(double t) {
    if (model_ == ShipModel::TableA) return table_->state(t);
    if (model_ == ShipModel::WavesB) return waves_->state(t);
    return recorded_->state(t);
  }

 private:
  ShipModel model_;
  const RecordedShipMotion* recorded_;
  std::optional<TableShipMotion> table_;
  std::optional<WaveShipMotion> waves_;
};

/// First control tick >= t_arrival (within the world's delivery tolerance) [s].
double delivery_tick(double t_arrival, double control_rate_hz) {
  auto k = static_cast<long>(std::floor((t_arrival - kDeliveryTolerance_s) * control_rate_hz)) - 1;
  k = std::max(k, 0L);
  while (static_cast<double>(k) / control_rate_hz + kDeliveryTolerance_s < t_arrival) ++k;
  return static_cast<double>(k) / control_rate_hz;
}

}  // namespace

SynthRecord run_synth(const WorldParams& w, const SynthParams& sp, std::uint64_t seed) {
  w.validate("world");
  sp.validate("synth");
  if (w.ship_model == ShipModel::RecordedC && !(w.ship_c->duration_s() >= sp.duration_s))
    throw InvalidParameter("synth.duration_s", check::fmt(sp.duration_s),
                           "<= the ship track's " + check::fmt(w.ship_c->duration_s()) + " s");
  Ship ship(w, seed);
  // The world's streams and draw order for the ship receiver (ClosedLoop::sample_ship).
  std::mt19937_64 rng_ship(stream_seed(seed, RandomStream::ShipGps));
  std::mt19937_64 rng_link(stream_seed(seed, RandomStream::Link));
  GaussMarkov3 own_err(w.ship_nav.gps, 1.0 / w.ship_nav.gps.rate_hz, rng_ship);
  CommonGpsError common(w.uav_nav.gps, stream_seed(seed, RandomStream::CommonGps));
  const double w_common = std::sqrt(w.gps_common_mode_fraction);
  const double w_own = std::sqrt(1.0 - w.gps_common_mode_fraction);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double latency = w.ship_nav.gps.latency_s + w.link.latency_s;

  SynthRecord rec;
  const double T = sp.duration_s;
  rec.ship_nav.reserve(static_cast<std::size_t>(std::ceil(T * w.ship_nav.gps.rate_hz)) + 2);
  rec.truth.reserve(static_cast<std::size_t>(std::ceil(T * sp.truth_rate_hz)) + 2);
  long n_gps = 0, n_truth = 0;
  for (;;) {
    const double t_gps = static_cast<double>(n_gps) / w.ship_nav.gps.rate_hz;
    const double t_truth = static_cast<double>(n_truth) / sp.truth_rate_hz;
    const double t = std::min(t_gps, t_truth);
    if (t > T) break;
    const ShipState s = ship.state(t);
    const DeckState d = deck_from_ship(s, w.p_S_pad_m);
    if (t_gps == t) {
      ++n_gps;
      const Vec3 own = own_err.next(rng_ship);
      const Vec3 dv(n01(rng_ship), n01(rng_ship), n01(rng_ship));
      const double dpsi = n01(rng_ship);
      const bool lost = u01(rng_link) < w.link.loss_probability;
      bool dropped = false;
      for (const TimeWindow& win : w.ship_nav.dropouts) dropped = dropped || win.contains(t);
      const Vec3 common_err = common.at(t);
      const double t_rx = delivery_tick(t + latency, w.control_rate_hz);
      if (!lost && !dropped && t_rx <= T) {
        Delivered<stack::ShipNavSample> m;
        m.t_delivered_s = t_rx;
        m.t_rx_s = t + w.ship_nav.gps.latency_s + w.link.latency_s;  // as the world computes it
        m.m.t_s = t;
        m.m.p_W_m = d.p_W_pad_m + w_own * own + w_common * common_err;
        m.m.v_W_mps = d.v_W_pad_mps + w.ship_nav.gps.sigma_vel_mps * dv;
        m.m.heading_rad = wrap_pi(d.attitude_rad.yaw + w.ship_nav.heading_noise_rad * dpsi);
        rec.ship_nav.push_back(m);
      }
    }
    if (t_truth == t) {
      ++n_truth;
      rec.truth.push_back({t, s, d});
    }
  }
  // Delivery order is by t_rx (the latency is the same for every sample, so it already is).
  return rec;
}

}  // namespace ffibvs::sim
