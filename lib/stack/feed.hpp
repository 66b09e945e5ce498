#pragma once
/// \file feed.hpp
/// The delivery rule of the landing stack's measurements, shared by the closed-loop simulator
/// (sim/world.cpp) and by replay (replay/replay.hpp) so that it exists once:
///
///   Before LandingStack::step(t), every measurement not yet given whose reception time t_rx
///   satisfies t_rx <= t + kFeedTolerance_s is added, in t_rx order; equal t_rx: ship GPS/INS
///   first, then camera frames, then UAV GPS/INS; within one source, in its reception order.
///
/// Only the UAV/camera order matters to the stack: a camera frame is turned into a pad fix with
/// the latest UAV attitude and position. A frame received at the same instant as a UAV sample
/// was exposed earlier (camera latency exceeds navigation latency), so it goes first, with the
/// older navigation sample. The simulator records in its datasets the t_rx it fed here (the
/// true arrival time), so replay of a written dataset feeds the same order for any latencies.

#include <algorithm>
#include <cstddef>
#include <limits>
#include <vector>

#include "stack/measurements.hpp"

namespace ffibvs::stack {

/// Slack of the t_rx <= t comparison [s]: absorbs the rounding of t_sample + latency against the
/// tick times k / rate.
inline constexpr double kFeedTolerance_s = 1e-9;

/// True when a measurement received at t_rx_s [s] is due at the control tick t_s [s].
constexpr bool is_due(double t_rx_s, double t_s) { return t_rx_s <= t_s + kFeedTolerance_s; }

/// A measurement with the time it reached the stack.
template <class M>
struct Received {
  double t_rx_s = 0.0;  ///< Reception time [s] (the sample's own time of validity is m.t_s).
  M m{};
};

/// A read cursor over a vector of Received<M> sorted by t_rx_s, usable as a feed queue.
template <class M>
class ReceivedCursor {
 public:
  explicit ReceivedCursor(const std::vector<Received<M>>& v) : v_(&v) {}
  bool empty() const { return i_ >= v_->size(); }
  const Received<M>& front() const { return (*v_)[i_]; }
  void pop() { ++i_; }
  std::size_t position() const { return i_; }

 private:
  const std::vector<Received<M>>* v_;
  std::size_t i_ = 0;
};

/// Feeds what is due at tick t_s by the rule above. Each queue offers empty(), front(), pop()
/// and is in reception order; `t_rx_of(element)` gives an element's reception time [s];
/// `sink(element)` is called once per delivered element (overload it on the element types, see
/// Overloaded). Returns the number of elements delivered. No allocation.
template <class ShipQueue, class UavQueue, class CameraQueue, class TimeOf, class Sink>
int feed_due(double t_s, ShipQueue& ship, UavQueue& uav, CameraQueue& camera, TimeOf&& t_rx_of,
             Sink&& sink) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  int n = 0;
  for (;;) {
    const double ts = ship.empty() ? inf : t_rx_of(ship.front());
    const double tc = camera.empty() ? inf : t_rx_of(camera.front());
    const double tu = uav.empty() ? inf : t_rx_of(uav.front());
    const double first = std::min(ts, std::min(tc, tu));
    if (!is_due(first, t_s)) return n;
    ++n;
    if (ts == first) {
      sink(ship.front());
      ship.pop();
    } else if (tc == first) {
      sink(camera.front());
      camera.pop();
    } else {
      sink(uav.front());
      uav.pop();
    }
  }
}

/// Combines lambdas into one overloaded callable (for feed_due's sink).
template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

}  // namespace ffibvs::stack
