// Closed-loop kinematic tests of the IBVS law: an ideal level camera (position and yaw
// integrated with the commanded world velocity, Euler, dt = 1 ms) above a level pad square
// (4 points, side 2.2 m, pad at z = 0).
//  (a) static pad: ||e|| decays exponentially at rate lambda;
//  (b) pad moving north at 5.14 m/s: with feed-forward of the pad velocity the error goes to
//      ~0, without it the features settle at the predicted lag f v / (lambda Z);
//  (c) the adaptive gain slows the descent while the pad is off-centre, and still converges.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "camera/pinhole.hpp"
#include "ibvs/ibvs.hpp"

namespace ffibvs::ibvs {
namespace {

struct LoopConfig {
  double fx = 0.0, fy = 0.0;
  IbvsParams params;
  LevelParams level;
  Vec3 p_W_C0 = Vec3(3.0, -2.0, -10.0);  // camera 10 m above the pad, offset (3 N, -2 E) m
  double yaw0 = 0.15;                     // [rad], pad heading 0
  Vec3 v_pad_W = Vec3::Zero();            // pad velocity [m/s]
  bool feed_forward = false;
  double dt = 1e-3, duration = 10.0;
};

struct LoopTrace {
  std::vector<double> t, err_norm, altitude;
  Vec3 p_W_C_end, p_W_P_end;
  double yaw_end = 0.0;
  Eigen::Matrix<double, 8, 1> e_end;
  bool ever_saturated = false, all_valid = true;
};

LoopConfig default_config() {
  const camera::PinholeParams cam = camera::pinhole_from_hfov(1.79, 2048, 1536);  // paper sim
  LoopConfig c;
  c.fx = cam.fx_px;
  c.fy = cam.fy_px;
  c.params.adaptive_gain = false;
  c.params.square_compensation = true;
  c.params.depth = DepthSource::MarkerGeometry;
  c.params.max_vxy_mps = 100.0;
  c.params.max_vz_mps = 100.0;
  c.params.max_yaw_rate_radps = 100.0;
  c.params.min_singular_ratio = 1e-9;
  c.level.lambda = 1.0;
  c.level.side_m = 2.2;
  c.level.desired_altitude_m = 8.0;
  return c;
}

LoopTrace run_loop(const LoopConfig& c) {
  const Mat3 R_B_C = R_body_cam_down();
  LoopTrace tr;
  Vec3 p_W_C = c.p_W_C0;
  double yaw = c.yaw0;
  const int steps = static_cast<int>(std::lround(c.duration / c.dt));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * c.dt;
    const Vec3 p_W_P = c.v_pad_W * t;  // pad centre, heading 0
    // Pad corners in template order: image x = east, image y = south at heading 0.
    const Mat3 R_VC_W = (rot_z(yaw) * R_B_C).transpose();
    std::array<Vec2, 4> s;
    for (int i = 0; i < 4; ++i) {
      const double h = 0.5 * c.level.side_m;
      const Vec3 corner_W =
          p_W_P + Vec3(-h * kSquareTemplate[i][1], h * kSquareTemplate[i][0], 0.0);
      const Vec3 p_VC = R_VC_W * (corner_W - p_W_C);
      s[i] = Vec2(c.fx * p_VC.x() / p_VC.z(), c.fy * p_VC.y() / p_VC.z());
    }
    const double altitude = p_W_P.z() - p_W_C.z();
    const IbvsOutput out = ibvs_step(c.params, c.level, c.fx, c.fy, s, altitude);
    tr.all_valid = tr.all_valid && out.valid;
    tr.ever_saturated = tr.ever_saturated || out.saturated;
    tr.t.push_back(t);
    tr.err_norm.push_back(out.error_px.norm());
    tr.altitude.push_back(altitude);
    if (k == steps) {
      tr.p_W_C_end = p_W_C;
      tr.p_W_P_end = p_W_P;
      tr.yaw_end = yaw;
      tr.e_end = out.error_px;
      break;
    }
    const Vec2 ff = c.feed_forward ? Vec2(c.v_pad_W.x(), c.v_pad_W.y()) : Vec2::Zero();
    const Vec4 cmd = world_command(out.v_VC, yaw, R_B_C, ff);
    p_W_C += c.dt * cmd.head<3>();
    yaw += c.dt * cmd(3);
  }
  return tr;
}

// Least-squares slope of log||e|| against t over samples with ||e|| >= floor.
double log_error_slope(const LoopTrace& tr, double floor, double* max_dev) {
  double n = 0, st = 0, sy = 0, stt = 0, sty = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    if (tr.err_norm[k] < floor) break;
    const double y = std::log(tr.err_norm[k]);
    n += 1;
    st += tr.t[k];
    sy += y;
    stt += tr.t[k] * tr.t[k];
    sty += tr.t[k] * y;
  }
  const double slope = (n * sty - st * sy) / (n * stt - st * st);
  const double icpt = (sy - slope * st) / n;
  *max_dev = 0.0;
  for (std::size_t k = 0; k < tr.t.size() && tr.err_norm[k] >= floor; ++k)
    *max_dev = std::max(*max_dev, std::abs(std::log(tr.err_norm[k]) - (icpt + slope * tr.t[k])));
  return slope;
}

void check_exponential_decay(const LoopConfig& c) {
  const LoopTrace tr = run_loop(c);
  ASSERT_TRUE(tr.all_valid);
  EXPECT_FALSE(tr.ever_saturated);
  ASSERT_GT(tr.err_norm.front(), 100.0);  // a real initial error
  double max_dev = 0.0;
  const double slope = log_error_slope(tr, 1e-3, &max_dev);
  ::testing::Test::RecordProperty("log_error_slope", std::to_string(slope));
  ::testing::Test::RecordProperty("max_log_deviation", std::to_string(max_dev));
  EXPECT_NEAR(slope, -c.level.lambda, 0.02 * c.level.lambda);
  EXPECT_LT(max_dev, 0.02);  // a straight line in log scale: exponential from the start
  // Converged: above the pad at the desired altitude, heading aligned with the pad.
  EXPECT_LT(tr.err_norm.back(), 0.1);
  EXPECT_LT((tr.p_W_C_end.head<2>() - tr.p_W_P_end.head<2>()).norm(), 1e-3);
  EXPECT_NEAR(tr.p_W_P_end.z() - tr.p_W_C_end.z(), c.level.desired_altitude_m, 1e-3);
  EXPECT_NEAR(wrap_pi(tr.yaw_end), 0.0, 1e-4);
}

TEST(IbvsKinematicLoop, StaticPadErrorDecaysAtRateLambda) {
  check_exponential_decay(default_config());
}

TEST(IbvsKinematicLoop, StaticPadErrorDecaysAtRateLambdaOtherGainAndPixels) {
  LoopConfig c = default_config();
  c.level.lambda = 0.6;
  c.fy = 0.97 * c.fx;  // non-square pixels
  c.params.depth = DepthSource::Altitude;
  c.p_W_C0 = Vec3(-2.5, 3.0, -10.0);
  c.yaw0 = -0.2;
  c.duration = 16.0;
  check_exponential_decay(c);
}

TEST(IbvsKinematicLoop, MovingPadWithFeedForwardConverges) {
  LoopConfig c = default_config();
  c.v_pad_W = Vec3(5.14, 0.0, 0.0);  // 10 kn north
  c.feed_forward = true;
  c.duration = 15.0;
  const LoopTrace tr = run_loop(c);
  ASSERT_TRUE(tr.all_valid);
  double worst_point = 0.0;
  for (int i = 0; i < 4; ++i) worst_point = std::max(worst_point, tr.e_end.segment<2>(2 * i).norm());
  ::testing::Test::RecordProperty("worst_point_error_px", std::to_string(worst_point));
  EXPECT_LT(worst_point, 0.5);
  EXPECT_LT((tr.p_W_C_end.head<2>() - tr.p_W_P_end.head<2>()).norm(), 0.01);
}

TEST(IbvsKinematicLoop, MovingPadWithoutFeedForwardLagsByVOverLambda) {
  LoopConfig c = default_config();
  c.v_pad_W = Vec3(5.14, 0.0, 0.0);
  c.feed_forward = false;
  c.duration = 15.0;
  const LoopTrace tr = run_loop(c);
  ASSERT_TRUE(tr.all_valid);
  // Steady state: the camera moves with the pad, so -lambda L^+ e = v_pad in the camera frame.
  // The error is a uniform image shift delta (an exact square at the desired side and angle 0),
  // for which L^+ e = -(Z/f) delta along (vx, vy): delta = -f v_VC / (lambda Z). Heading 0 puts
  // north along -y_VC, so delta_y = -fy * 5.14 / (lambda Z_d) (the pad ahead, toward the image
  // top) and the camera trails the pad by v / lambda metres.
  const double Z = c.level.desired_altitude_m;
  const double delta_y = -c.fy * 5.14 / (c.level.lambda * Z);
  ASSERT_GT(std::abs(delta_y), 5.0);
  ::testing::Test::RecordProperty("predicted_lag_px", std::to_string(delta_y));
  ::testing::Test::RecordProperty("measured_lag_px", std::to_string(tr.e_end(1)));
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(tr.e_end(2 * i + 1), delta_y, 0.1 * std::abs(delta_y)) << "point " << i;
    EXPECT_NEAR(tr.e_end(2 * i), 0.0, 0.01 * std::abs(delta_y)) << "point " << i;
  }
  EXPECT_NEAR(tr.e_end.norm(), 2.0 * std::abs(delta_y), 0.1 * 2.0 * std::abs(delta_y));
  EXPECT_NEAR(tr.p_W_P_end.x() - tr.p_W_C_end.x(), 5.14 / c.level.lambda, 0.05 * 5.14);
}

TEST(IbvsKinematicLoop, AdaptiveGainSlowsDescentWhileOffCentre) {
  LoopConfig off = default_config();
  off.p_W_C0 = Vec3(6.0, -4.0, -14.0);  // far off the pad, high
  off.level.desired_altitude_m = 5.0;
  off.duration = 30.0;
  LoopConfig on = off;
  on.params.adaptive_gain = true;
  on.params.k_per_px = 0.02;
  on.params.c0_px = 0.0;
  const LoopTrace a = run_loop(off), b = run_loop(on);
  ASSERT_TRUE(a.all_valid && b.all_valid);
  // The horizontal error decays at rate lambda, so compare while the pad is still far off
  // (first 0.5 s, centre offset > 100 px).
  const std::size_t half_second = 500;
  const double descent_off = a.altitude[0] - a.altitude[half_second];
  const double descent_on = b.altitude[0] - b.altitude[half_second];
  ::testing::Test::RecordProperty("descent_off_m", std::to_string(descent_off));
  ::testing::Test::RecordProperty("descent_on_m", std::to_string(descent_on));
  EXPECT_GT(descent_off, 1.0);
  EXPECT_LT(descent_on, 0.2 * descent_off);
  EXPECT_LT(b.err_norm.back(), 0.5);  // still converges
  EXPECT_NEAR(b.altitude.back(), 5.0, 0.01);
}

}  // namespace
}  // namespace ffibvs::ibvs
