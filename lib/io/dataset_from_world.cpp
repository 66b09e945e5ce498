#include "io/dataset_from_world.hpp"

#include <utility>

namespace ffibvs::io {

Dataset dataset_from_world(const sim::WorldRecord& rec, const sim::WorldOutcome* outcome, std::string name) {
  Dataset d;
  d.name = std::move(name);
  d.has_ship_nav = d.has_uav_nav = d.has_detections = true;
  d.ship_nav.reserve(rec.ship_nav.size());
  for (const auto& x : rec.ship_nav) d.ship_nav.push_back({x.t_rx_s, x.m});
  d.uav_nav.reserve(rec.uav_nav.size());
  for (const auto& x : rec.uav_nav) d.uav_nav.push_back({x.t_rx_s, x.m});
  d.camera.reserve(rec.camera.size());
  for (const auto& x : rec.camera) d.camera.push_back({x.t_rx_s, x.m});
  d.truth.reserve(rec.ticks.size());
  d.commands.reserve(rec.ticks.size());
  for (const auto& t : rec.ticks) {
    TruthRow r;
    r.t_s = t.t_s;
    r.p_W_pad_m = t.deck.p_W_pad_m;
    r.v_W_pad_mps = t.deck.v_W_pad_mps;
    r.deck_attitude_rad = t.deck.attitude_rad;
    r.p_W_uav_m = t.uav.p_W_m;
    r.v_W_uav_mps = t.uav.v_W_mps;
    r.uav_attitude_rad = t.uav.attitude_rad;
    d.truth.push_back(r);
    LoggedCommand c;
    c.t_s = t.t_s;
    c.state = t.step.mission.state;
    c.ibvs_level = t.step.mission.ibvs_level;
    c.command_W = t.step.command_W;
    if (t.step.estimate.valid) {
      c.est_p_NE_m = t.step.estimate.fused.p_NE_m;
      c.est_v_NE_mps = t.step.estimate.fused.v_NE_mps;
    }
    d.commands.push_back(c);
  }
  d.events = rec.transitions;
  if (!d.events.empty() && d.events.front().reason == mission::Reason::Start) d.start_state = d.events.front().state;
  if (outcome) {
    TouchdownLog td;
    td.touchdown = outcome->touchdown;
    if (outcome->touchdown) {
      td.t_s = outcome->td.t_s;
      td.p_D_m = outcome->td.touchdown_D_m;
      td.error_m = outcome->td.error_m;
      td.vz_rel_mps = outcome->td.vz_rel_mps;
    }
    d.touchdown = td;
  }
  return d;
}

}  // namespace ffibvs::io
