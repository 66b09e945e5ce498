#include "io/trace_io.hpp"

#include <cstdio>

namespace ffibvs::io {

std::string kinematic_trace_csv(const std::vector<sim::KinematicSample>& trace) {
  std::string f =
      "t_s,state,reason,velocity_source,ibvs_level,"
      "uav_n_m,uav_e_m,uav_d_m,pad_n_m,pad_e_m,pad_d_m,"
      "est_pad_n_m,est_pad_e_m,est_pad_vn_mps,est_pad_ve_mps,true_pad_vn_mps,true_pad_ve_mps,"
      "gps_live,cam_live,nis_gps,nis_cam,"
      "vis1,vis2,vis3,side_err1_px,side_err2_px,side_err3_px,"
      "cmd_vn_mps,cmd_ve_mps,cmd_vd_mps,cmd_yaw_rate_radps,ibvs_cond,ibvs_ad_z,ibvs_centre_px\n";
  char buf[1024];
  for (const auto& s : trace) {
    const auto& st = s.step;
    const auto& e = st.estimate;
    std::snprintf(buf, sizeof buf,
                  "%.3f,%s,%s,%s,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,"
                  "%d,%d,%.4g,%.4g,%d,%d,%d,%.3f,%.3f,%.3f,%.4f,%.4f,%.4f,%.4f,%.4g,%.4f,%.2f\n",
                  st.t_s, mission::to_string(st.mission.state), mission::to_string(st.mission.reason),
                  mission::to_string(st.mission.velocity_source), st.mission.ibvs_level,
                  s.p_W_uav_m.x(), s.p_W_uav_m.y(), s.p_W_uav_m.z(), s.deck.p_W_pad_m.x(),
                  s.deck.p_W_pad_m.y(), s.deck.p_W_pad_m.z(), e.fused.p_NE_m.x(), e.fused.p_NE_m.y(),
                  e.fused.v_NE_mps.x(), e.fused.v_NE_mps.y(), s.deck.v_W_pad_mps.x(),
                  s.deck.v_W_pad_mps.y(), e.gps.live, e.camera.live, e.gps.nis, e.camera.nis,
                  st.level_visible[0], st.level_visible[1], st.level_visible[2], st.side_error_px[0],
                  st.side_error_px[1], st.side_error_px[2], st.command_W[0], st.command_W[1],
                  st.command_W[2], st.command_W[3], st.ibvs_active ? st.ibvs.condition_number : 0.0,
                  st.ibvs_active ? st.ibvs.ad_z : 0.0, st.ibvs_active ? st.ibvs.centre_offset_px : 0.0);
    f += buf;
  }
  return f;
}

}  // namespace ffibvs::io
