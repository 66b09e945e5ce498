// Image sequences and times.csv: round trips, and every bad input reported with the file (line,
// field) it comes from; detections through the dataset format's one writer and reader (lib/io).
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "formats/dataset_reader.hpp"
#include "formats/importers.hpp"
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

}  // namespace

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
                                        EXPECT_NEAR(f.m.t_s, 0.1 * seen, 1e-9);
                                        EXPECT_NEAR(f.t_rx_s, 0.1 * seen + 0.05, 1e-9);
                                        ++seen;
                                      });
  ASSERT_EQ(frames.size(), 4u);
  for (const auto& f : frames) {
    const auto lv = pad::extract_features(p, f.m);
    EXPECT_TRUE(lv[1].complete && lv[2].complete) << f.m.t_s;
  }
  // The detections, through the dataset format's one writer and reader, read back unchanged.
  write(d / "det.csv", io::detections_csv(frames));
  const auto back = io::read_detections_csv(d / "det.csv");
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(back[i].m.t_s, frames[i].m.t_s);
    EXPECT_EQ(back[i].t_rx_s, frames[i].t_rx_s);
    ASSERT_EQ(back[i].m.count, frames[i].m.count);
    for (int j = 0; j < frames[i].m.count; ++j)
      for (std::size_t k = 0; k < 4; ++k)
        EXPECT_EQ(back[i].m.detections[j].corners_px[k], frames[i].m.detections[j].corners_px[k]);
  }
  // The one-call form replay uses: same detections, and a size check against the camera.
  const auto again = detect_images(d, d / "times.csv", p, cam);
  ASSERT_EQ(again.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(again[i].m.count, frames[i].m.count);
    EXPECT_DOUBLE_EQ(again[i].t_rx_s, again[i].m.t_s);
  }
  EXPECT_NE(error_of([&] { detect_images(d, d / "times.csv", p, camera::pinhole_from_hfov(1.2, 800, 600)); })
                .find("f0.png: image 640x480 px, expected 800x600 px"),
            std::string::npos);
  // The same frames from the video (JPEG-compressed: looser), and a video with a frame too many.
  write(d / "vtimes.csv", "t_s\n0.0\n0.1\n0.2\n0.3\n");
  ImageSequence vs(d / "v.avi", d / "vtimes.csv", 640, 480);
  const auto vframes = detect_sequence(vs, p, DetectorParams{}, true);
  ASSERT_EQ(vframes.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(vframes[i].m.count, frames[i].m.count) << i;
  write(d / "vtimes3.csv", "t_s\n0.0\n0.1\n0.2\n");
  ImageSequence vs3(d / "v.avi", d / "vtimes3.csv", 640, 480);
  EXPECT_NE(error_of([&] { detect_sequence(vs3, p, DetectorParams{}, true); }).find("v.avi#3: no timestamp in"),
            std::string::npos);
  write(d / "vtimes5.csv", "t_s\n0.0\n0.1\n0.2\n0.3\n0.4\n");
  ImageSequence vs5(d / "v.avi", d / "vtimes5.csv", 640, 480);
  EXPECT_NE(error_of([&] { detect_sequence(vs5, p, DetectorParams{}, true); }).find("vtimes5.csv:6: t_s: no frame for this row"),
            std::string::npos);
}
