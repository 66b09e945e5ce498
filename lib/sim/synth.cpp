#include "sim/synth.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

#include "core/error.hpp"
#include "stack/feed.hpp"

namespace ffibvs::sim {

void SynthParams::validate(std::string_view prefix) const {
  check::open(prefix, "duration_s", duration_s, 0.0, 1e7);
  check::open(prefix, "truth_rate_hz", truth_rate_hz, 0.0, 1000.0);
}

namespace {

/// The ship in one of the three models, advanced in non-decreasing time.
class Ship {
 public:
  Ship(const WorldParams& w, std::uint64_t seed) : model_(w.ship_model), recorded_(w.ship_c.get()) {
    if (model_ == ShipModel::TableA)
      table_.emplace(run_ship_a_params(w.ship_a, seed));
    else if (model_ == ShipModel::WavesB)
      waves_.emplace(run_ship_b_params(w.ship_b, seed));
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

/// The first control tick k / rate at which a sample received at t_rx is due (stack::is_due, the
/// world's delivery rule) [s].
double delivery_tick(double t_rx, double control_rate_hz) {
  auto k = static_cast<long>(std::floor((t_rx - stack::kFeedTolerance_s) * control_rate_hz)) - 1;
  k = std::max(k, 0L);
  while (!stack::is_due(t_rx, static_cast<double>(k) / control_rate_hz)) ++k;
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
  // The world's sensor, streams and draw order for the ship receiver (ClosedLoop::sample_ship).
  ShipNavSensor gps(w.ship_nav.gps, w.ship_nav.heading_noise_rad, w.gps_common_mode_fraction,
                    stream_seed(seed, RandomStream::ShipGps), w.ship_nav.ins,
                    stream_seed(seed, RandomStream::ShipIns));
  std::mt19937_64 rng_link(stream_seed(seed, RandomStream::Link));
  CommonGpsError common(w.uav_nav.gps, stream_seed(seed, RandomStream::CommonGps));
  std::uniform_real_distribution<double> u01(0.0, 1.0);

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
      const stack::ShipNavSample sample = gps.sample(t, d, common);
      const bool lost = u01(rng_link) < w.link.loss_probability;
      bool dropped = false;
      for (const TimeWindow& win : w.ship_nav.dropouts) dropped = dropped || win.contains(t);
      const double t_rx = t + w.ship_nav.gps.latency_s + w.link.latency_s;  // as the world's
      const double t_tick = delivery_tick(t_rx, w.control_rate_hz);
      if (!lost && !dropped && t_tick <= T) {
        Delivered<stack::ShipNavSample> m;
        m.t_delivered_s = t_tick;
        m.t_rx_s = t_rx;
        m.m = sample;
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
