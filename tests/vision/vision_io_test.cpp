// Image sequences, times.csv and the detections CSV: round trips, and every bad input reported
// with the file (line, field) it comes from.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "vision/renderer.hpp"
#include "vision/vision_io.hpp"

using namespace ffibvs;
using namespace ffibvs::vision;
namespace fs = std::filesystem;

namespace {

/// A fresh directory under the test's temporary directory.
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ffibvs_vision_io_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& f, const std::string& text) { std::ofstream(f, std::ios::binary) << text; }

/// The message of the InputError f throws ("(no throw)" if none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no throw)";
}

LoggedFrame frame(double t, std::initializer_list<int> ids) {
  LoggedFrame lf;
  lf.t_rx_s = t + 0.05;
  pad::CameraFrame& f = lf.frame;
  f.t_s = t;
  for (int id : ids) {
    pad::Detection d;
    d.id = id;
    for (std::size_t k = 0; k < 4; ++k) d.corners_px[k] = Vec2(100.25 * id + 10.5 * k, 7.125 + 3.0625 * k + t);
    f.add(d);
  }
  return lf;
}

}  // namespace

TEST(DetectionsCsv, RoundTripsFramesIncludingEmptyOnes) {
  const std::vector<LoggedFrame> in{frame(0.0, {0, 1, 2, 3, 8}), frame(0.1, {}), frame(0.2, {4}), frame(0.3, {})};
  const std::string text = detections_csv(in);
  // The dataset format's columns (io/log_format.hpp), in order.
  EXPECT_EQ(text.substr(0, text.find('\n')), "t_s,t_rx_s,tag_id,u0_px,v0_px,u1_px,v1_px,u2_px,v2_px,u3_px,v3_px");
  EXPECT_NE(text.find("\n0.100000,0.150000,-1,,,,,,,,\n"), std::string::npos);
  const auto out = parse_detections_csv(text, "x.csv");
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_DOUBLE_EQ(out[i].frame.t_s, in[i].frame.t_s);
    EXPECT_NEAR(out[i].t_rx_s, in[i].t_rx_s, 1e-9);
    ASSERT_EQ(out[i].frame.count, in[i].frame.count);
    for (int j = 0; j < in[i].frame.count; ++j) {
      const auto& a = out[i].frame.detections[static_cast<std::size_t>(j)];
      const auto& b = in[i].frame.detections[static_cast<std::size_t>(j)];
      EXPECT_EQ(a.id, b.id);
      for (std::size_t k = 0; k < 4; ++k) EXPECT_LT((a.corners_px[k] - b.corners_px[k]).norm(), 1e-4);
    }
  }
  const fs::path d = fresh_dir("roundtrip");
  write_detections_csv(d / "det.csv", in);
  EXPECT_FALSE(fs::exists(d / "det.csv.partial"));
  EXPECT_EQ(read_detections_csv(d / "det.csv").size(), in.size());
}

TEST(DetectionsCsv, NamesTheLineAndFieldOfABadRow) {
  const std::string h = "t_s,t_rx_s,tag_id,u0_px,v0_px,u1_px,v1_px,u2_px,v2_px,u3_px,v3_px\n";
  const std::string ok = "0.1,0.15,3,1,2,3,4,5,6,7,8\n";
  auto err = [&](const std::string& body) { return error_of([&] { parse_detections_csv(h + body, "d.csv"); }); };
  EXPECT_EQ(err(ok), "(no throw)");
  EXPECT_NE(err("0.1,0.15,3,1,2,3,4,x,6,7,8\n").find("d.csv:2: u2_px: \"x\" is not a number"), std::string::npos);
  EXPECT_NE(err(ok + "0.2,0.25,3,1,2,3,4,5,6,7\n").find("d.csv:3: 10 fields, expected 11"), std::string::npos);
  EXPECT_NE(err("0.1,0.15,-2,1,2,3,4,5,6,7,8\n").find("d.csv:2: tag_id"), std::string::npos);
  EXPECT_NE(err(ok + "0.05,0.1,1,1,2,3,4,5,6,7,8\n").find("d.csv:3: t_s: 0.05 is before"), std::string::npos);
  EXPECT_NE(err(ok + "0.1,0.15,3,1,2,3,4,5,6,7,8\n").find("d.csv:3: tag_id: 3 appears twice"), std::string::npos);
  EXPECT_NE(err(ok + "0.1,0.2,4,1,2,3,4,5,6,7,8\n").find("d.csv:3: t_rx_s: 0.2 differs"), std::string::npos);
  EXPECT_NE(err("0.1,0.15,-1,,,,,5,,,\n").find("d.csv:2: u2_px: must be empty"), std::string::npos);
  EXPECT_NE(err("0.1,0.15,-1,,,,,,,,\n0.1,0.15,2,1,2,3,4,5,6,7,8\n").find("d.csv:3: tag_id"), std::string::npos);
  EXPECT_NE(err(",0.15,3,1,2,3,4,5,6,7,8\n").find("d.csv:2: t_s: missing"), std::string::npos);
  EXPECT_NE(err("0.1,,3,1,2,3,4,5,6,7,8\n").find("d.csv:2: t_rx_s: missing"), std::string::npos);
  EXPECT_NE(err("nan,0.15,3,1,2,3,4,5,6,7,8\n").find("d.csv:2: t_s: nan is not finite"), std::string::npos);
  EXPECT_NE(error_of([] { parse_detections_csv("t,id\n", "d.csv"); }).find("d.csv:1: expected the header"), std::string::npos);
  // The previous (pre-dataset) header is refused, not misread.
  EXPECT_NE(error_of([] { parse_detections_csv("t_s,id,u0_px,v0_px,u1_px,v1_px,u2_px,v2_px,u3_px,v3_px\n", "d.csv"); })
                .find("d.csv:1: expected the header"),
            std::string::npos);
  EXPECT_NE(error_of([] { read_detections_csv("/nonexistent/d.csv"); }).find("/nonexistent/d.csv: no such"), std::string::npos);
}

TEST(ReadFrameTimes, NamesTheLineOfAMissingOrBadTime) {
  const fs::path d = fresh_dir("times");
  write(d / "a.csv", "# comment\nt_s\n0.0\n0.1\n\n0.2\n");
  const FrameTimes ft = read_frame_times(d / "a.csv");
  ASSERT_EQ(ft.t_s.size(), 3u);
  EXPECT_DOUBLE_EQ(ft.t_s[2], 0.2);
  EXPECT_EQ(ft.line[2], 6);
  write(d / "b.csv", "image,t_s\nx.png,0.0\ny.png,\n");
  EXPECT_NE(error_of([&] { read_frame_times(d / "b.csv"); }).find("b.csv:3: t_s: missing"), std::string::npos);
  write(d / "c.csv", "time\n0.0\n");
  EXPECT_NE(error_of([&] { read_frame_times(d / "c.csv"); }).find("c.csv:1: header has no column t_s"), std::string::npos);
  write(d / "e.csv", "t_s\n0.2\n0.1\n");
  EXPECT_NE(error_of([&] { read_frame_times(d / "e.csv"); }).find("e.csv:3: t_s: 0.1 is before"), std::string::npos);
  write(d / "f.csv", "t_s,image\n0.2\n");
  EXPECT_NE(error_of([&] { read_frame_times(d / "f.csv"); }).find("f.csv:2: 1 fields, the header has 2"), std::string::npos);
  write(d / "g.csv", "t_s,t_rx_s\n0.0,0.04\n0.1,x\n");
  EXPECT_NE(error_of([&] { read_frame_times(d / "g.csv"); }).find("g.csv:3: t_rx_s: \"x\" is not a number"),
            std::string::npos);
  write(d / "h.csv", "t_s,t_rx_s\n0.0,0.04\n0.1,0.16\n");
  const FrameTimes rx = read_frame_times(d / "h.csv");
  ASSERT_EQ(rx.t_rx_s.size(), 2u);
  EXPECT_DOUBLE_EQ(rx.t_rx_s[1], 0.16);
  EXPECT_TRUE(ft.t_rx_s.empty());
  EXPECT_NE(error_of([&] { read_frame_times(d / "none.csv"); }).find("none.csv: no such times file"), std::string::npos);
}

TEST(ImageSequence, NamesTheFileOfEveryBadInput) {
  const fs::path d = fresh_dir("bad");
  const cv::Mat small(48, 64, CV_8UC1, cv::Scalar(128));
  ASSERT_TRUE(cv::imwrite((d / "a.png").string(), small));
  write(d / "b.png", "this is not a PNG");
  write(d / "times2.csv", "t_s\n0.0\n0.1\n");
  write(d / "times1.csv", "t_s\n0.0\n");
  write(d / "times3.csv", "t_s\n0.0\n0.1\n0.2\n");
  // Wrong size: the first image.
  {
    ImageSequence s(d, d / "times2.csv", 2048, 1536);
    cv::Mat g;
    double t;
    std::string name;
    EXPECT_NE(error_of([&] { s.next(g, t, name); }).find("a.png: image 64x48 px, expected 2048x1536 px"),
              std::string::npos);
  }
  // Unreadable: the second image.
  {
    ImageSequence s(d, d / "times2.csv");
    cv::Mat g;
    double t;
    std::string name;
    ASSERT_TRUE(s.next(g, t, name));
    EXPECT_EQ(g.cols, 64);
    EXPECT_NE(error_of([&] { s.next(g, t, name); }).find("b.png: cannot read as an image"), std::string::npos);
  }
  // Missing timestamp: 2 images, 1 row; and a row without an image.
  EXPECT_NE(error_of([&] { ImageSequence s(d, d / "times1.csv"); }).find("b.png: no timestamp in"), std::string::npos);
  EXPECT_NE(error_of([&] { ImageSequence s(d, d / "times3.csv"); }).find("times3.csv:4: t_s: no image for this row"),
            std::string::npos);
  // Timed by name: a name that is not there, an image left without a time.
  write(d / "named.csv", "image,t_s\na.png,0.0\nc.png,0.1\n");
  EXPECT_NE(error_of([&] { ImageSequence s(d, d / "named.csv"); }).find("named.csv:3: image: no file \"c.png\""),
            std::string::npos);
  write(d / "named1.csv", "image,t_s\nb.png,0.0\n");
  EXPECT_NE(error_of([&] { ImageSequence s(d, d / "named1.csv"); }).find("a.png: no timestamp in"), std::string::npos);
  EXPECT_NE(error_of([&] { ImageSequence s(d / "nope", d / "times1.csv"); }).find("nope: no such image directory or video"),
            std::string::npos);
  const fs::path empty = fresh_dir("empty");
  EXPECT_NE(error_of([&] { ImageSequence s(empty, d / "times1.csv"); }).find("no image files"), std::string::npos);
}

TEST(DetectSequence, DetectsRenderedFramesFromADirectoryAndAVideo) {
  // A small camera close to the pad keeps the files small.
  const pad::PadLayout p = pad::PadLayout::paper_default();
  const camera::PinholeParams cam = camera::pinhole_from_hfov(1.2, 640, 480);
  PadRenderer r(p, cam, RenderParams{});
  const fs::path d = fresh_dir("frames");
  std::mt19937_64 rng(31);
  std::string times = "image,t_s\n";
  cv::VideoWriter video((d / "v.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(640, 480), false);
  ASSERT_TRUE(video.isOpened());
  for (int k = 0; k < 4; ++k) {
    ViewPose v;
    v.p_W_cam_m = Vec3(0.02 * k, 0.0, -(1.6 - 0.1 * k));
    v.R_W_C = rot_z(0.1 * k) * R_body_cam_down();
    const cv::Mat img = r.render(v, rng);
    const std::string name = std::string("f").append(std::to_string(k)).append(".png");
    ASSERT_TRUE(cv::imwrite((d / name).string(), img));
    video.write(img);
    times += name + "," + std::to_string(0.1 * k) + "\n";
  }
  video.release();
  write(d / "times.csv", times);
  ImageSequence s(d, d / "times.csv", 640, 480);
  EXPECT_EQ(s.size(), 4u);
  int seen = 0;
  const auto frames = detect_sequence(s, p, DetectorParams{}, false, 0.05,
                                      [&](const std::string& name, const LoggedFrame& f, const DetectStats&) {
                                        EXPECT_NE(name.find(std::string("f").append(std::to_string(seen)).append(".png")), std::string::npos);
                                        EXPECT_NEAR(f.frame.t_s, 0.1 * seen, 1e-9);
                                        EXPECT_NEAR(f.t_rx_s, 0.1 * seen + 0.05, 1e-9);
                                        ++seen;
                                      });
  ASSERT_EQ(frames.size(), 4u);
  for (const auto& f : frames) {
    const auto lv = pad::extract_features(p, f.frame);
    EXPECT_TRUE(lv[1].complete && lv[2].complete) << f.frame.t_s;
  }
  // The CSV of the detections reads back to the same frames.
  write_detections_csv(d / "det.csv", frames);
  const auto back = read_detections_csv(d / "det.csv");
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(back[i].frame.count, frames[i].frame.count);
  // The one-call form replay uses: same detections, and a size check against the camera.
  const auto again = detect_images(d, d / "times.csv", p, cam);
  ASSERT_EQ(again.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(again[i].frame.count, frames[i].frame.count);
    EXPECT_DOUBLE_EQ(again[i].t_rx_s, again[i].frame.t_s);
  }
  EXPECT_NE(error_of([&] { detect_images(d, d / "times.csv", p, camera::pinhole_from_hfov(1.2, 800, 600)); })
                .find("f0.png: image 640x480 px, expected 800x600 px"),
            std::string::npos);
  // The same frames from the video (JPEG-compressed: looser), and a video with a frame too many.
  write(d / "vtimes.csv", "t_s\n0.0\n0.1\n0.2\n0.3\n");
  ImageSequence vs(d / "v.avi", d / "vtimes.csv", 640, 480);
  const auto vframes = detect_sequence(vs, p, DetectorParams{}, true);
  ASSERT_EQ(vframes.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(vframes[i].frame.count, frames[i].frame.count) << i;
  write(d / "vtimes3.csv", "t_s\n0.0\n0.1\n0.2\n");
  ImageSequence vs3(d / "v.avi", d / "vtimes3.csv", 640, 480);
  EXPECT_NE(error_of([&] { detect_sequence(vs3, p, DetectorParams{}, true); }).find("v.avi#3: no timestamp in"),
            std::string::npos);
  write(d / "vtimes5.csv", "t_s\n0.0\n0.1\n0.2\n0.3\n0.4\n");
  ImageSequence vs5(d / "v.avi", d / "vtimes5.csv", 640, 480);
  EXPECT_NE(error_of([&] { detect_sequence(vs5, p, DetectorParams{}, true); }).find("vtimes5.csv:6: t_s: no frame for this row"),
            std::string::npos);
}
