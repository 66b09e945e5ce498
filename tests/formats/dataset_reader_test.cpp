// read_dataset and CsvReader on hand-written files: every bad-input case names file, line, column.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>
#include <unistd.h>

#include "formats/csv_reader.hpp"
#include "formats/dataset_reader.hpp"
#include "formats/importers.hpp"
#include "formats/log_format.hpp"

namespace ffibvs::io {
namespace {

namespace fs = std::filesystem;

// A small valid dataset: 3 UAV samples, 2 ship samples, 2 frames (one without tags).
std::map<std::string, std::string> valid_files() {
  return {
      {"uav_nav.csv",
       "t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,roll_rad,pitch_rad,yaw_rad\n"
       "0,0,1,2,-10,0.5,0,0,0.01,0.02,0.3\n"
       "0.1,0.1,1.05,2,-10,0.5,0,0,0.01,0.02,0.3\n"
       "0.2,0.2,1.1,2,-10,0.5,0,0,0.01,0.02,0.3\n"},
      {"ship_nav.csv",
       "t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,heading_rad,source\n"
       "0,0.05,0,0,0,5,0,0,0,sim\n"
       "0.1,0.15,0.5,0,0,5,0,0,0,sim\n"},
      {"detections.csv",
       "t_s,t_rx_s,tag_id,u0_px,v0_px,u1_px,v1_px,u2_px,v2_px,u3_px,v3_px\n"
       "0.05,0.1,3,10,10,20,10,20,20,10,20\n"
       "0.05,0.1,7,30,30,40,30,40,40,30,40\n"
       "0.15,0.2,-1,,,,,,,,\n"},
  };
}

fs::path write_dataset(const std::string& name, const std::map<std::string, std::string>& files) {
  const fs::path dir = fs::temp_directory_path() / ("ffibvs_reader_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& [f, text] : files) std::ofstream(dir / f, std::ios::binary) << text;
  return dir;
}

// Reads a dataset whose file `file` has `text`, expects a CsvError at (file, line, column).
void expect_error(const std::string& name, const std::string& file, const std::string& text, long line,
                  const std::string& column, const std::string& what_part) {
  auto files = valid_files();
  files[file] = text;
  const fs::path dir = write_dataset(name, files);
  try {
    read_dataset(dir);
    ADD_FAILURE() << name << ": no error";
  } catch (const CsvError& e) {
    EXPECT_EQ(fs::path(e.file()).filename().string(), file) << name;
    EXPECT_EQ(e.line(), line) << name << ": " << e.what();
    EXPECT_EQ(e.column(), column) << name << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find(what_part), std::string::npos) << name << ": " << e.what();
  }
  fs::remove_all(dir);
}

const char* kUavHeader = "t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,roll_rad,pitch_rad,yaw_rad\n";

TEST(ReadDataset, ValidSmallDataset) {
  const fs::path dir = write_dataset("valid", valid_files());
  const Dataset d = read_dataset(dir);
  ASSERT_EQ(d.uav_nav.size(), 3u);
  EXPECT_DOUBLE_EQ(d.uav_nav[1].m.p_W_m.x(), 1.05);
  EXPECT_DOUBLE_EQ(d.uav_nav[2].m.attitude_rad.yaw, 0.3);
  ASSERT_EQ(d.ship_nav.size(), 2u);
  EXPECT_TRUE(d.has_ship_nav);
  EXPECT_DOUBLE_EQ(d.ship_nav[1].t_rx_s, 0.15);
  EXPECT_DOUBLE_EQ(d.ship_nav[1].m.v_W_mps.x(), 5.0);
  ASSERT_EQ(d.camera.size(), 2u);
  EXPECT_EQ(d.camera[0].m.count, 2);
  EXPECT_EQ(d.camera[0].m.detections[1].id, 7);
  EXPECT_DOUBLE_EQ(d.camera[0].m.detections[1].corners_px[2].y(), 40.0);
  EXPECT_EQ(d.camera[1].m.count, 0);
  EXPECT_DOUBLE_EQ(d.camera[1].t_rx_s, 0.2);
  EXPECT_TRUE(d.truth.empty());
  EXPECT_TRUE(d.commands.empty());
  EXPECT_DOUBLE_EQ(d.last_rx_s(), 0.2);
  fs::remove_all(dir);
}

TEST(ReadDataset, CameraOnlyWithoutShipNav) {
  auto files = valid_files();
  files.erase("ship_nav.csv");
  const fs::path dir = write_dataset("camonly", files);
  const Dataset d = read_dataset(dir);
  EXPECT_FALSE(d.has_ship_nav);
  EXPECT_TRUE(d.ship_nav.empty());
  fs::remove_all(dir);
}

TEST(ReadDataset, MissingStream) {
  auto files = valid_files();
  files.erase("uav_nav.csv");
  const fs::path dir = write_dataset("missing", files);
  try {
    read_dataset(dir);
    ADD_FAILURE();
  } catch (const CsvError& e) {
    EXPECT_EQ(fs::path(e.file()).filename(), "uav_nav.csv");
    EXPECT_NE(std::string(e.what()).find("missing stream"), std::string::npos);
  }
  fs::remove_all(dir);
  EXPECT_THROW(read_dataset(fs::temp_directory_path() / "ffibvs_no_such_dataset"), InputError);
}

// Replay reads what a dataset has (DatasetNeeds): ship_nav.csv alone (an NMEA import) is a
// dataset; one without any navigation stream is refused naming the imports that write them; a
// required stream that is missing names the command that writes it.
TEST(ReadDataset, PartialDatasetsAndWhatWritesAMissingStream) {
  auto files = valid_files();
  files.erase("uav_nav.csv");
  files.erase("detections.csv");
  fs::path dir = write_dataset("ship_only", files);
  const Dataset d = read_dataset(dir, DatasetNeeds{false, false});
  EXPECT_FALSE(d.has_uav_nav);
  EXPECT_FALSE(d.has_detections);
  EXPECT_TRUE(d.has_ship_nav);
  EXPECT_EQ(d.ship_nav.size(), 2u);
  try {
    read_dataset(dir);
    ADD_FAILURE() << "no error";
  } catch (const CsvError& e) {
    EXPECT_EQ(fs::path(e.file()).filename(), "uav_nav.csv");
    EXPECT_NE(std::string(e.what()).find("ffibvs import px4 --uav"), std::string::npos) << e.what();
  }
  try {
    read_dataset(dir, DatasetNeeds{false, true});
    ADD_FAILURE() << "no error";
  } catch (const CsvError& e) {
    EXPECT_EQ(fs::path(e.file()).filename(), "detections.csv");
    EXPECT_NE(std::string(e.what()).find("ffibvs detect"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
  files.erase("ship_nav.csv");
  files["truth.csv"] = "";
  dir = write_dataset("no_nav", files);
  try {
    read_dataset(dir, DatasetNeeds{false, false});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no navigation stream"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ffibvs import nmea"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(ReadDataset, MissingColumn) {
  expect_error("miss_col", "uav_nav.csv",
               "t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,roll_rad,pitch_rad\n0,0,1,2,3,4,5,6,7,8\n", 1, "yaw_rad",
               "missing column");
}

TEST(ReadDataset, DuplicatedColumn) {
  expect_error("dup_col", "uav_nav.csv",
               "t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,roll_rad,pitch_rad,yaw_rad,n_m\n", 1, "n_m", "duplicated");
}

TEST(ReadDataset, UnknownUnit) {
  expect_error("unit", "uav_nav.csv",
               "t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,roll_rad,pitch_rad,yaw_deg\n0,0,1,2,3,4,5,6,7,8,9\n", 1,
               "yaw_deg", "unknown unit");
}

TEST(ReadDataset, WrongColumnCount) {
  expect_error("few", "uav_nav.csv", std::string(kUavHeader) + "0,0,1,2,3,4,5,6,7,8,9\n0.1,0.1,1,2,3,4,5,6,7,8\n",
               3, "", "too few");
  expect_error("many", "uav_nav.csv", std::string(kUavHeader) + "0,0,1,2,3,4,5,6,7,8,9,10\n", 2, "", "too many");
}

TEST(ReadDataset, NonNumericText) {
  expect_error("text", "uav_nav.csv", std::string(kUavHeader) + "0,0,1,2,3,4,5,6,7,8,9\n0.1,0.1,1,2,x3,4,5,6,7,8,9\n",
               3, "d_m", "not a number");
  expect_error("partial", "uav_nav.csv", std::string(kUavHeader) + "0,0,1.5.2,2,3,4,5,6,7,8,9\n", 2, "n_m",
               "not a number");
}

TEST(ReadDataset, EmptyNumericCell) {
  expect_error("empty", "uav_nav.csv", std::string(kUavHeader) + "0,0,1,2,3,,5,6,7,8,9\n", 2, "vn_mps", "empty cell");
  expect_error("blank", "uav_nav.csv", std::string(kUavHeader) + "0,0,1,2,3, ,5,6,7,8,9\n", 2, "vn_mps", "empty cell");
}

// An import without altitude or heading (NMEA RMC-only epochs, no HDT) writes empty d_m and
// heading_rad cells: read as NaN (not available). The other ship columns stay required.
TEST(ReadDataset, ShipNavEmptyDownAndHeadingAreNotAvailable) {
  const std::string h = "t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,heading_rad,source\n";
  auto files = valid_files();
  files["ship_nav.csv"] = h + "0,0.05,0,0,,5,0,0,0.3,nmea\n0.1,0.15,0.5,0,-2,5,0,0,,nmea\n";
  const fs::path dir = write_dataset("ship_empty_cells", files);
  const Dataset d = read_dataset(dir);
  fs::remove_all(dir);
  ASSERT_EQ(d.ship_nav.size(), 2u);
  EXPECT_TRUE(std::isnan(d.ship_nav[0].m.p_W_m.z()));
  EXPECT_DOUBLE_EQ(d.ship_nav[0].m.heading_rad, 0.3);
  EXPECT_DOUBLE_EQ(d.ship_nav[1].m.p_W_m.z(), -2.0);
  EXPECT_TRUE(std::isnan(d.ship_nav[1].m.heading_rad));
  EXPECT_DOUBLE_EQ(d.ship_nav[1].m.p_W_m.x(), 0.5);
  for (const auto& [col, row] : std::vector<std::pair<std::string, std::string>>{
           {"n_m", "0,0,,0,0,5,0,0,0,nmea"}, {"e_m", "0,0,0,,0,5,0,0,0,nmea"},
           {"vn_mps", "0,0,0,0,0,,0,0,0,nmea"}, {"vd_mps", "0,0,0,0,0,5,0,,0,nmea"}})
    expect_error("ship_empty_" + col, "ship_nav.csv", h + row + "\n", 2, col, "empty cell");
  // An empty cell is not a licence for an implausible one.
  expect_error("ship_d_absurd", "ship_nav.csv", h + "0,0,0,0,1e300,5,0,0,0,nmea\n", 2, "d_m", "not plausible");
  expect_error("ship_heading_absurd", "ship_nav.csv", h + "0,0,0,0,0,5,0,0,1e9,nmea\n", 2, "heading_rad",
               "not plausible");
}

// The deck INS/MRU's roll_rad, pitch_rad (issue 18): trailing optional columns. A file without
// them (written before them, or by hand) reads with NaN attitude; with them, values and empty
// cells (no INS) read as written; only one of the two, a non-number, NaN/Inf text or a tilt beyond
// pi/2 is a CsvError naming file, line and column.
TEST(ReadDataset, ShipNavInsRollPitchOptionalColumns) {
  // Without the columns (valid_files' ship_nav.csv has the 10 leading ones only).
  {
    const fs::path dir = write_dataset("ship_ins_absent", valid_files());
    const Dataset d = read_dataset(dir);
    fs::remove_all(dir);
    ASSERT_EQ(d.ship_nav.size(), 2u);
    for (const auto& x : d.ship_nav) {
      EXPECT_TRUE(std::isnan(x.m.roll_rad));
      EXPECT_TRUE(std::isnan(x.m.pitch_rad));
    }
  }
  const std::string h = "t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,heading_rad,source,roll_rad,pitch_rad\n";
  {
    auto files = valid_files();
    files["ship_nav.csv"] = h + "0,0.05,0,0,0,5,0,0,0,sim,0.012345678901234567,-0.03\n0.1,0.15,0.5,0,0,5,0,0,0,nmea,,\n";
    const fs::path dir = write_dataset("ship_ins_present", files);
    const Dataset d = read_dataset(dir);
    fs::remove_all(dir);
    ASSERT_EQ(d.ship_nav.size(), 2u);
    EXPECT_EQ(d.ship_nav[0].m.roll_rad, 0.012345678901234567);
    EXPECT_EQ(d.ship_nav[0].m.pitch_rad, -0.03);
    EXPECT_TRUE(std::isnan(d.ship_nav[1].m.roll_rad));
    EXPECT_TRUE(std::isnan(d.ship_nav[1].m.pitch_rad));
    EXPECT_EQ(d.ship_nav[1].m.p_W_m.x(), 0.5);  // the other columns unchanged by the extra two
  }
  {  // any column order (the reader finds columns by name)
    auto files = valid_files();
    files["ship_nav.csv"] =
        "pitch_rad,t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,heading_rad,roll_rad,source\n"
        "0.2,0,0.05,0,0,0,5,0,0,0,0.1,sim\n";
    const fs::path dir = write_dataset("ship_ins_order", files);
    const Dataset d = read_dataset(dir);
    fs::remove_all(dir);
    ASSERT_EQ(d.ship_nav.size(), 1u);
    EXPECT_EQ(d.ship_nav[0].m.roll_rad, 0.1);
    EXPECT_EQ(d.ship_nav[0].m.pitch_rad, 0.2);
  }
  const std::string h10 = "t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,heading_rad,source";
  expect_error("ship_ins_roll_only", "ship_nav.csv", h10 + ",roll_rad\n0,0,0,0,0,5,0,0,0,sim,0.1\n", 1, "pitch_rad",
               "come together");
  expect_error("ship_ins_pitch_only", "ship_nav.csv", h10 + ",pitch_rad\n0,0,0,0,0,5,0,0,0,sim,0.1\n", 1, "roll_rad",
               "come together");
  expect_error("ship_ins_no_source", "ship_nav.csv",
               "t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,heading_rad,roll_rad,pitch_rad\n0,0,0,0,0,5,0,0,0,0,0\n", 1,
               "source", "missing column");
  expect_error("ship_ins_roll_tilt", "ship_nav.csv", h + "0,0,0,0,0,5,0,0,0,sim,1.6,0\n", 2, "roll_rad",
               "not plausible");
  expect_error("ship_ins_pitch_tilt", "ship_nav.csv", h + "0,0,0,0,0,5,0,0,0,sim,0,-1.6\n", 2, "pitch_rad",
               "not plausible");
  expect_error("ship_ins_nan", "ship_nav.csv", h + "0,0,0,0,0,5,0,0,0,sim,nan,0\n", 2, "roll_rad", "NaN");
  expect_error("ship_ins_inf", "ship_nav.csv", h + "0,0,0,0,0,5,0,0,0,sim,0,inf\n", 2, "pitch_rad", "Inf");
  expect_error("ship_ins_text", "ship_nav.csv", h + "0,0,0,0,0,5,0,0,0,sim,0.1x,0\n", 2, "roll_rad", "not a number");
  expect_error("ship_ins_short_row", "ship_nav.csv", h + "0,0,0,0,0,5,0,0,0,sim,0.1\n", 2, "", "too few cells");
  // pi/2 itself is plausible (the bound is inclusive).
  auto files = valid_files();
  files["ship_nav.csv"] = h + "0,0.05,0,0,0,5,0,0,0,sim,1.5707963267948966,-1.5707963267948966\n";
  const fs::path dir = write_dataset("ship_ins_bound", files);
  EXPECT_NO_THROW(read_dataset(dir));
  fs::remove_all(dir);
}

TEST(ReadDataset, NanOrInfNotAllowed) {
  expect_error("nan", "uav_nav.csv", std::string(kUavHeader) + "0,0,1,2,3,4,5,6,nan,8,9\n", 2, "roll_rad", "NaN");
  expect_error("inf", "ship_nav.csv",
               "t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,heading_rad,source\n0,0,inf,0,0,5,0,0,0,sim\n", 2, "n_m",
               "Inf");
}

TEST(ReadDataset, TimeBackwardsOrRepeated) {
  expect_error("back", "uav_nav.csv", std::string(kUavHeader) + "0.2,0.2,1,2,3,4,5,6,7,8,9\n0.1,0.2,1,2,3,4,5,6,7,8,9\n",
               3, "t_s", "goes backwards");
  expect_error("repeat", "uav_nav.csv", std::string(kUavHeader) + "0.2,0.2,1,2,3,4,5,6,7,8,9\n0.2,0.3,1,2,3,4,5,6,7,8,9\n",
               3, "t_s", "repeated");
  expect_error("rx_back", "uav_nav.csv", std::string(kUavHeader) + "0.1,0.3,1,2,3,4,5,6,7,8,9\n0.2,0.25,1,2,3,4,5,6,7,8,9\n",
               3, "t_rx_s", "goes backwards");
  expect_error("rx_early", "uav_nav.csv", std::string(kUavHeader) + "0.1,0.05,1,2,3,4,5,6,7,8,9\n", 2, "t_rx_s",
               "before the sample time");
  expect_error("frame_back", "detections.csv",
               "t_s,t_rx_s,tag_id,u0_px,v0_px,u1_px,v1_px,u2_px,v2_px,u3_px,v3_px\n0.2,0.2,-1,,,,,,,,\n"
               "0.1,0.2,-1,,,,,,,,\n",
               3, "t_s", "goes backwards");
}

TEST(ReadDataset, TruncatedLastLine) {
  expect_error("trunc", "uav_nav.csv", std::string(kUavHeader) + "0,0,1,2,3,4,5,6,7,8,9\n0.1,0.1,1,2,3,4,5,6,7,8,9",
               3, "", "truncated");
}

TEST(ReadDataset, DetectionRules) {
  const std::string h = "t_s,t_rx_s,tag_id,u0_px,v0_px,u1_px,v1_px,u2_px,v2_px,u3_px,v3_px\n";
  expect_error("det_empty_corner", "detections.csv", h + "0,0,3,10,10,20,10,20,,10,20\n", 2, "v2_px", "empty cell");
  expect_error("det_notag_corners", "detections.csv", h + "0,0,-1,1,,,,,,,\n", 2, "u0_px", "must have empty");
  expect_error("det_dup", "detections.csv", h + "0,0,3,1,1,2,1,2,2,1,2\n0,0,3,1,1,2,1,2,2,1,2\n", 3, "tag_id", "twice");
  expect_error("det_id", "detections.csv", h + "0,0,3.5,1,1,2,1,2,2,1,2\n", 2, "tag_id", "not an integer");
  expect_error("det_rx", "detections.csv", h + "0,0,3,1,1,2,1,2,2,1,2\n0,0.1,4,1,1,2,1,2,2,1,2\n", 3, "t_rx_s",
               "differ");
}

// detections.csv has one writer (io::detections_csv: import, detect, the simulator's datasets) and
// one reader (read_detections_csv, also inside read_dataset): frames with and without tags, odd
// corner values and reception times round-trip exactly (17 significant digits).
TEST(DetectionsCsv, OneWriterAndOneReaderRoundTripExactly) {
  std::vector<stack::Received<stack::CameraFrame>> in(4);
  for (std::size_t i = 0; i < in.size(); ++i) {
    in[i].m.t_s = 0.1 * static_cast<double>(i) + 1.0 / 3.0;
    in[i].t_rx_s = in[i].m.t_s + 0.047;
    const int tags = i == 1 || i == 3 ? 0 : static_cast<int>(i) + 2;  // frames 1 and 3: no tag seen
    for (int k = 0; k < tags; ++k) {
      pad::Detection d;
      d.id = 7 * k + static_cast<int>(i);
      for (std::size_t c = 0; c < 4; ++c)
        d.corners_px[c] = Vec2(100.0 / 7.0 * (k + 1) + std::sqrt(2.0) * c, 1536.0 - std::exp(1.0) * (c + i));
      in[i].m.add(d);
    }
  }
  const std::string text = detections_csv(in);
  EXPECT_EQ(text.substr(0, text.find('\n')), "t_s,t_rx_s,tag_id,u0_px,v0_px,u1_px,v1_px,u2_px,v2_px,u3_px,v3_px");
  const fs::path dir = fs::temp_directory_path() / ("ffibvs_det_roundtrip_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "detections.csv", std::ios::binary) << text;
  const auto out = read_detections_csv(dir / "detections.csv");
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(out[i].m.t_s, in[i].m.t_s);
    EXPECT_EQ(out[i].t_rx_s, in[i].t_rx_s);
    ASSERT_EQ(out[i].m.count, in[i].m.count) << i;
    for (int k = 0; k < in[i].m.count; ++k) {
      const auto& a = out[i].m.detections[static_cast<std::size_t>(k)];
      const auto& b = in[i].m.detections[static_cast<std::size_t>(k)];
      EXPECT_EQ(a.id, b.id);
      for (std::size_t c = 0; c < 4; ++c) EXPECT_EQ(a.corners_px[c], b.corners_px[c]);
    }
  }
  // Written again from what was read: the same bytes.
  EXPECT_EQ(detections_csv(out), text);
  fs::remove_all(dir);
  try {
    read_detections_csv("/nonexistent/detections.csv");
    ADD_FAILURE() << "no throw";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/detections.csv"), std::string::npos) << e.what();
  }
}

// Finite but absurd numbers (docs/verbs.md, "Plausible inputs") are refused in every stream the
// reader reads, naming file, line and column; an empty estimate cell of commands.csv stays allowed.
TEST(ReadDataset, EveryStreamRefusesImplausibleNumbers) {
  const auto csv = [](const auto& columns, const std::vector<std::string>& rows) {
    std::string s;
    for (const auto c : columns) {
      if (!s.empty()) s += ',';
      s += c;
    }
    s += '\n';
    for (const auto& r : rows) s += r + '\n';
    return s;
  };
  const std::string truth0 = "0,1,2,3,0.1,0.2,0.3,0.01,0.02,0.03,4,5,-6,0.4,0.5,0.6,0.04,0.05,0.06,7,8,9,0.07,0.08,0.09";
  const std::string cmd0 = "0,Rendezvous,GpsGuidance,0,1,2,3,0.1,,,,,0,0,1,1,0,0,0,0,0,0,0,0";
  const std::string ev0 = "0,Rendezvous,Start";
  {  // the valid rows read
    auto files = valid_files();
    files["truth.csv"] = csv(logfmt::kTruthColumns, {truth0});
    files["commands.csv"] = csv(logfmt::kCommandsColumns, {cmd0});
    files["events.csv"] = csv(logfmt::kEventsColumns, {ev0});
    const fs::path dir = write_dataset("plausible_ok", files);
    const Dataset d = read_dataset(dir);
    ASSERT_EQ(d.truth.size(), 1u);
    ASSERT_EQ(d.commands.size(), 1u);
    EXPECT_TRUE(std::isnan(d.commands[0].est_p_NE_m.x()));
    fs::remove_all(dir);
  }
  const auto with = [](std::string row, std::size_t col, const std::string& v) {
    std::vector<std::string> cells;
    std::size_t at = 0;
    for (std::size_t c; (c = row.find(',', at)) != std::string::npos; at = c + 1) cells.push_back(row.substr(at, c - at));
    cells.push_back(row.substr(at));
    cells[col] = v;
    std::string out;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i > 0) out += ',';
      out += cells[i];
    }
    return out;
  };
  expect_error("p_ship_n", "ship_nav.csv",
               "t_s,t_rx_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,heading_rad,source\n0,0,1e300,0,0,5,0,0,0,sim\n", 2, "n_m",
               "1e+300 m is not plausible");
  expect_error("p_uav_v", "uav_nav.csv", std::string(kUavHeader) + "0,0,1,2,3,400,5,6,7,8,9\n", 2, "vn_mps",
               "400 m/s is not plausible");
  expect_error("p_det_px", "detections.csv",
               "t_s,t_rx_s,tag_id,u0_px,v0_px,u1_px,v1_px,u2_px,v2_px,u3_px,v3_px\n0,0,3,1,1,2,1,2,2e6,1,2\n", 2,
               "v2_px", "px is not plausible");
  expect_error("p_truth_t", "truth.csv", csv(logfmt::kTruthColumns, {with(truth0, 0, "1e9")}), 2, "t_s",
               "1000000000 s is not plausible");
  expect_error("p_truth_pad", "truth.csv", csv(logfmt::kTruthColumns, {with(truth0, 1, "1e300")}), 2, "pad_n_m",
               "m is not plausible");
  expect_error("p_truth_uav_v", "truth.csv", csv(logfmt::kTruthColumns, {with(truth0, 15, "-1e4")}), 2,
               "uav_vd_mps", "m/s is not plausible");
  expect_error("p_truth_deck", "truth.csv", csv(logfmt::kTruthColumns, {with(truth0, 8, "1e5")}), 2,
               "deck_pitch_rad", "rad is not plausible");
  expect_error("p_cmd_v", "commands.csv", csv(logfmt::kCommandsColumns, {with(cmd0, 4, "1e300")}), 2, "cmd_vn_mps",
               "m/s is not plausible");
  expect_error("p_cmd_yaw", "commands.csv", csv(logfmt::kCommandsColumns, {with(cmd0, 7, "1e3")}), 2,
               "cmd_yaw_rate_radps", "rad/s is not plausible");
  expect_error("p_cmd_est", "commands.csv", csv(logfmt::kCommandsColumns, {with(cmd0, 9, "3e7")}), 2, "est_e_m",
               "m is not plausible");
  expect_error("p_cmd_est_v", "commands.csv", csv(logfmt::kCommandsColumns, {with(cmd0, 11, "-1e6")}), 2,
               "est_ve_mps", "m/s is not plausible");
  expect_error("p_events_t", "events.csv", csv(logfmt::kEventsColumns, {ev0, "1e300,Ibvs1,DwellInZone"}), 3, "t_s",
               "s is not plausible");
}

// CsvReader's own line reading (64 KiB blocks, a buffer that grows for longer lines): CRLF ends a
// line as LF does; rows cross block boundaries; a 300 KB cell (several blocks) reads whole; line
// numbers stay right after it.
TEST(CsvReader, LinesAcrossBlocksCrlfAndLongLines) {
  const fs::path file = fs::temp_directory_path() / "ffibvs_csv_lines_test.csv";
  const std::string long_text(300'000, 'x');
  std::string text = "t_s,note\r\n";
  constexpr int kRows = 20'000;  // ~250 KB of short rows, then the long one, then one more
  for (int i = 0; i < kRows; ++i) text += std::to_string(i) + ".5,row" + std::to_string(i) + (i % 2 ? "\r\n" : "\n");
  text += "-1," + long_text + "\n";
  text += "7,last\r\n";
  std::ofstream(file, std::ios::binary) << text;
  CsvReader<2> r(file, {"t_s", "note"});
  for (int i = 0; i < kRows; ++i) {
    ASSERT_TRUE(r.next_row()) << i;
    ASSERT_EQ(r.number(0), i + 0.5) << i;
    ASSERT_EQ(r.text(1), "row" + std::to_string(i)) << i;  // no '\r' left
    ASSERT_EQ(r.line(), i + 2);
  }
  ASSERT_TRUE(r.next_row());
  EXPECT_EQ(r.number(0), -1.0);
  EXPECT_EQ(r.text(1), long_text);
  ASSERT_TRUE(r.next_row());
  EXPECT_EQ(r.number(0), 7.0);
  EXPECT_EQ(r.text(1), "last");
  EXPECT_EQ(r.line(), kRows + 3);
  EXPECT_FALSE(r.next_row());
  fs::remove(file);
}

TEST(ParseDouble, ExactAndStrict) {
  EXPECT_EQ(*parse_double("0.1"), 0.1);
  EXPECT_EQ(*parse_double("-1.2345678901234567e-5"), -1.2345678901234567e-5);
  EXPECT_EQ(*parse_double("+3"), 3.0);
  EXPECT_FALSE(parse_double(""));
  EXPECT_FALSE(parse_double("1,5"));
  EXPECT_FALSE(parse_double("1.5x"));
  EXPECT_FALSE(parse_double("0x10"));
  EXPECT_TRUE(std::isnan(*parse_double("nan")));
  // Round trip of %.17g for awkward values.
  for (double v : {0.1 + 0.2, 1.0 / 3.0, 6.02214076e23, -4.9406564584124654e-324}) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    EXPECT_EQ(*parse_double(buf), v) << buf;
  }
  EXPECT_EQ(*parse_integer("-12"), -12);
  EXPECT_FALSE(parse_integer("12.0"));
}

}  // namespace
}  // namespace ffibvs::io
