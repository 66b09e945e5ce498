// Fuzz harness: io::read_dataset (lib/io/dataset_reader.hpp), one file at a time inside an
// otherwise valid dataset directory.
//
// Input: byte 0 selects the fuzzed file, the rest is its content.
//   0 uav_nav.csv  1 detections.csv  2 ship_nav.csv  3 truth.csv  4 commands.csv  5 events.csv
//   6 touchdown.json
//   7 uav_nav.csv with detections.csv absent, read with require_detections = false
// The other files keep the valid content below (checked to load at start-up). Contract:
// read_dataset returns or throws InputError; a returned dataset satisfies the documented checks
// (times finite, t_s strictly increasing per stream, t_rx_s non-decreasing and >= t_s, at most
// pad::kMaxTags tags per frame, tag ids in [0, 1000)).
#include <array>
#include <cmath>
#include <string_view>

#include "formats/dataset_reader.hpp"
#include "formats/log_format.hpp"
#include "fuzz_common.hpp"

namespace ffibvs::fuzz::h_dataset {

constexpr const char* kName = "dataset";

struct BaseFile {
  std::string_view name, text;
};

// A small valid dataset (docs/log-format.md).
constexpr std::array<BaseFile, 7> kBase{{
    {"uav_nav.csv",
     "t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,roll_rad,pitch_rad,yaw_rad\n"
     "0,0.02,-30,0,-20,5,0,0,0,0,0\n"
     "0.1,0.12,-29.5,0,-20,5,0,0,0.01,-0.01,0.02\n"},
    {"detections.csv",
     "t_s,t_rx_s,tag_id,u0_px,v0_px,u1_px,v1_px,u2_px,v2_px,u3_px,v3_px\n"
     "0.05,0.1,3,100,100,150,100,150,150,100,150\n"
     "0.05,0.1,12,300,300,310,300,310,310,300,310\n"
     "0.15,0.2,-1,,,,,,,,\n"},
    {"ship_nav.csv",
     "t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,heading_rad,source\n"
     "0,0.05,0,0,0,5,0,0,0,sim\n"
     "0.2,0.25,1,0,0,5,0,0,0,sim\n"},
    {"truth.csv",
     "t_s,pad_n_m,pad_e_m,pad_d_m,pad_vn_mps,pad_ve_mps,pad_vd_mps,deck_roll_rad,deck_pitch_rad,"
     "deck_yaw_rad,uav_n_m,uav_e_m,uav_d_m,uav_vn_mps,uav_ve_mps,uav_vd_mps,uav_roll_rad,"
     "uav_pitch_rad,uav_yaw_rad,ship_n_m,ship_e_m,ship_d_m,ship_roll_rad,ship_pitch_rad,ship_yaw_rad\n"
     "0,0,0,0,5,0,0,0,0,0,-30,0,-20,5,0,0,0,0,0,-1,0,0.5,0,0,0\n"
     "0.1,0.5,0,0,5,0,0,0.01,0,0,-29.5,0,-20,5,0,0,0,0,0,-0.5,0,0.5,0.01,0,0\n"},
    {"commands.csv",
     "t_s,state,velocity_source,ibvs_level,cmd_vn_mps,cmd_ve_mps,cmd_vd_mps,cmd_yaw_rate_radps,"
     "est_n_m,est_e_m,est_vn_mps,est_ve_mps,est_var_vn_m2s2,est_var_ve_m2s2,gps_live,cam_live,"
     "nis_gps,nis_cam,vis1,vis2,vis3,side_err_px,ibvs_cond,ibvs_ad_z\n"
     "0,Rendezvous,GpsGuidance,0,1,0,0,0,,,,,,,0,0,,,0,0,0,,,\n"
     "0.1,Ibvs1,IbvsFeedForward,1,1,0,0.5,0,2,1,5,0,0.1,0.1,1,1,1.5,0.5,1,0,0,3.5,12,0.5\n"},
    {"events.csv",
     "t_s,state,reason\n"
     "0,Rendezvous,Start\n"
     "0.1,Ibvs1,DwellInZone\n"},
    {"touchdown.json",
     "{\"touchdown\": true, \"t_touchdown_s\": 12.5, \"touchdown_x_D_m\": 0.1, \"touchdown_y_D_m\": -0.05,"
     " \"touchdown_error_m\": 0.112, \"vz_rel_mps\": 0.4}\n"},
}};

template <class V>
void check_stream(const V& v, const char* what) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    fuzz::require(std::isfinite(v[i].m.t_s) && std::isfinite(v[i].t_rx_s), kName, what);
    fuzz::require(v[i].t_rx_s >= v[i].m.t_s, kName, what);
    if (i) {
      fuzz::require(v[i].m.t_s > v[i - 1].m.t_s, kName, what);
      fuzz::require(v[i].t_rx_s >= v[i - 1].t_rx_s, kName, what);
    }
  }
}

void check_dataset(const io::Dataset& d) {
  check_stream(d.uav_nav, "uav_nav times");
  check_stream(d.ship_nav, "ship_nav times");
  check_stream(d.camera, "camera frame times");
  for (const auto& f : d.camera) {
    fuzz::require(f.m.count >= 0 && f.m.count <= pad::kMaxTags, kName, "tag count");
    for (int k = 0; k < f.m.count; ++k) {
      const int id = f.m.detections[static_cast<std::size_t>(k)].id;
      fuzz::require(id >= 0 && id < 1000, kName, "tag id range");
    }
  }
  for (std::size_t i = 1; i < d.truth.size(); ++i) fuzz::require(d.truth[i].t_s > d.truth[i - 1].t_s, kName, "truth times");
  for (std::size_t i = 1; i < d.commands.size(); ++i)
    fuzz::require(d.commands[i].t_s > d.commands[i - 1].t_s, kName, "command times");
  (void)d.last_rx_s();
}

FFIBVS_FUZZ_TARGET(dataset) {
  static const fuzz::ScratchDir dir(kName);
  static const bool ready = [] {
    for (const auto& f : kBase) fuzz::write_file(dir / f.name, f.text);
    try {
      const io::Dataset d = io::read_dataset(dir.path());
      if (d.uav_nav.size() != 2 || d.camera.size() != 2 || d.commands.size() != 2 || !d.touchdown)
        fuzz::die(kName, "the base dataset does not read back as written");
    } catch (const std::exception& e) {
      fuzz::die(kName, std::string("the base dataset does not load: ") + e.what());
    }
    return true;
  }();
  (void)ready;
  if (size == 0) return 0;
  const unsigned sel = fuzz::selector(data[0], 8);
  const BaseFile& target = kBase[sel == 7 ? 0 : sel];
  if (sel == 7) std::filesystem::remove(dir / kBase[1].name);
  fuzz::write_file(dir / target.name, data + 1, size - 1);
  fuzz::expect_loads_or_input_error(kName, [&] { check_dataset(io::read_dataset(dir.path(), sel != 7)); });
  // Restore the valid directory for the next input.
  fuzz::write_file(dir / target.name, target.text);
  if (sel == 7) fuzz::write_file(dir / kBase[1].name, kBase[1].text);
  return 0;
}

}  // namespace ffibvs::fuzz::h_dataset
