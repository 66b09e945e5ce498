#pragma once
/// \file cvode_integrator.hpp
/// A small RAII wrapper over SUNDIALS CVODE (v6): one object owns the SUNContext, the state
/// N_Vector, the CVODE memory and the (non)linear solvers, and integrates a user "system"
///
///     struct System {
///       static constexpr int kStates = 6;                        // or: int size() const;
///       void rhs(double t, const double* y, double* ydot) const; // dy/dt, SI units
///       int n_roots() const;                                     // optional: root functions
///       void roots(double t, const double* y, double* g) const;  // optional: g_i(t, y)
///     };
///
/// `Cvode<System>` calls `System::rhs` through a plain function pointer (no std::function, no
/// virtual call), `advance_to(t)` stops exactly at t (CVodeSetStopTime) or earlier at the first
/// root of a g_i, and every CVODE failure becomes a CvodeError carrying the flag's name
/// (CVodeGetReturnFlagName). Nothing is allocated per advance_to call. CVODE's messages are
/// captured (not printed) and appended to the exception text.
///
/// The SUNDIALS headers stay in cvode_integrator.cpp: this header is plain C++.

#include <concepts>
#include <cstddef>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace ffibvs::sim {

/// CVODE settings. Time unit is the second; tolerances apply to every state component.
struct CvodeOptions {
  /// Adams-Moulton (non-stiff; fixed-point nonlinear solver) or BDF (stiff; Newton iteration
  /// with a dense direct linear solver and a difference-quotient Jacobian).
  enum Method : int { Adams = 0, Bdf = 1 };  // fixed type: validate() may see any int (UB otherwise)
  Method method = Adams;
  double rtol = 1e-8;       ///< Relative tolerance [-].
  double atol = 1e-10;      ///< Absolute tolerance [state units].
  double max_step_s = 0.05; ///< Largest internal step [s] (keeps short forcing periods resolved).
  int max_steps = 100000;   ///< Most internal steps per advance_to call before CV_TOO_MUCH_WORK.
  /// Use ffibvs' optimised copies of the serial N_Vector kernels (same results bit for bit;
  /// Debian's SUNDIALS is built without optimisation: see sim/internal/serial_vector_ops.hpp).
  /// false: SUNDIALS' own, e.g. as a benchmark baseline.
  bool fast_vector_ops = true;

  /// Throws InvalidParameter (key prefix.field) unless method is Adams/Bdf, rtol is in
  /// [1e-15, 1], atol is positive and finite, max_step_s is in [1e-6, 10] s, and max_steps >= 1.
  void validate(std::string_view prefix) const;
};

/// A CVODE call failed: flag() is the CVODE return flag, flag_name() its name ("CV_TOO_MUCH_WORK");
/// what() also names the CVODE function, the time and CVODE's own message.
class CvodeError : public std::runtime_error {
 public:
  CvodeError(int flag, std::string flag_name, const std::string& what)
      : std::runtime_error(what), flag_(flag), flag_name_(std::move(flag_name)) {}
  int flag() const { return flag_; }
  const std::string& flag_name() const { return flag_name_; }

 private:
  int flag_;
  std::string flag_name_;
};

/// How advance_to reaches its target time.
enum class StopMode {
  /// CVodeSetStopTime: the integrator steps exactly onto t_stop and never evaluates the
  /// right-hand side beyond it. Needed when the right-hand side changes at t_stop (a new
  /// control input, a contact); costs one step per call when calls are dense.
  Exact,
  /// CVODE may step past t_stop and returns its interpolant there (same order as the method,
  /// error of the order of the tolerances). Only for right-hand sides that are fixed functions
  /// of time and state; much cheaper for dense outputs (no step per output).
  Interpolate,
};

/// Outcome of advance_to: where the integrator stopped and why.
struct AdvanceResult {
  bool root_found = false; ///< true: stopped early at a root of some g_i.
  int root_index = -1;     ///< Lowest index i with g_i(t) = 0 when root_found, else -1.
  double t_s = 0.0;        ///< Time reached [s]: the requested t_stop exactly, or the root time.
};

namespace detail {

/// Type-erased callbacks: user points at the System.
using RhsFn = void (*)(void* user, double t, const double* y, double* ydot);
using RootFn = void (*)(void* user, double t, const double* y, double* g);

/// The non-template part of Cvode<System>: owns every SUNDIALS object.
class CvodeCore {
 public:
  CvodeCore(int n_states, int n_roots, RhsFn rhs, RootFn roots, void* user,
            const CvodeOptions& options, double t0_s, const double* y0);
  ~CvodeCore();
  CvodeCore(CvodeCore&&) noexcept;
  CvodeCore& operator=(CvodeCore&&) noexcept;
  CvodeCore(const CvodeCore&) = delete;
  CvodeCore& operator=(const CvodeCore&) = delete;

  AdvanceResult advance_to(double t_stop_s, StopMode mode);
  void reinit(double t_s, const double* y);
  void set_root_directions(const int* directions);
  double t_s() const;
  const double* y() const;
  int size() const;
  int n_roots() const;
  const int* roots_found() const;
  long num_steps() const;
  long num_rhs_evals() const;
  const CvodeOptions& options() const;

  struct Impl;  ///< Opaque: defined in cvode_integrator.cpp.

 private:
  std::unique_ptr<Impl> impl_;
};

template <class S>
concept HasRoots = requires(S& s, double t, const double* y, double* g) {
  { s.n_roots() } -> std::convertible_to<int>;
  s.roots(t, y, g);
};

template <class S>
int state_size(const S& s) {
  if constexpr (requires { S::kStates; }) {
    (void)s;
    return static_cast<int>(S::kStates);
  } else {
    return static_cast<int>(s.size());
  }
}

}  // namespace detail

/// CVODE integrating System (see the file comment). The System is owned (on the heap, so the
/// Cvode object can be moved while CVODE keeps a pointer to it); change its parameters through
/// system() and call reinit() whenever the right-hand side jumps.
template <class System>
class Cvode {
 public:
  /// Starts at time t0_s [s] with state y0 (size = System::kStates or system.size()).
  /// Throws InvalidParameter for bad options, std::invalid_argument for a wrong y0 size,
  /// CvodeError if CVODE refuses the setup.
  Cvode(System system, std::span<const double> y0, double t0_s, const CvodeOptions& options = {})
      : sys_(std::make_unique<System>(std::move(system))),
        core_(checked_size(*sys_, y0), roots_of(*sys_), &rhs_thunk, root_thunk(), sys_.get(),
              options, t0_s, y0.data()) {}

  /// Integrates to t_stop_s (>= t_s(); equal is a no-op) and returns the state there, or earlier
  /// at the first root. After a root, call advance_to again (with the same or a later time) to
  /// go on. mode: see StopMode (Exact by default). Either way t_s() == t_stop_s afterwards
  /// (bitwise) unless a root was found.
  /// Throws std::invalid_argument for t_stop_s < t_s() or non-finite, CvodeError on failure.
  AdvanceResult advance_to(double t_stop_s, StopMode mode = StopMode::Exact) {
    return core_.advance_to(t_stop_s, mode);
  }

  /// Restarts the integration at (t_s, y): needed after any jump of the state or of the
  /// right-hand side (CVodeReInit; root functions are kept). The first step tried is 0.1 times
  /// the last step taken (CVODE's own estimate before any step).
  void reinit(double t_s, std::span<const double> y) {
    if (static_cast<int>(y.size()) != core_.size())
      throw std::invalid_argument("Cvode::reinit: state size " + std::to_string(y.size()) +
                                  ", expected " + std::to_string(core_.size()));
    core_.reinit(t_s, y.data());
  }

  /// Which crossings of each root function stop the integration: -1 falling only, +1 rising only,
  /// 0 both (CVODE's default; CVodeSetRootDirection, kept across reinit). Crossings in the other
  /// direction are neither reported nor revisited, which also spares CVODE's check after a root
  /// return for a g that its own round-off keeps at exactly 0 (CV_ILL_INPUT "root found at and
  /// very near t").
  void set_root_directions(std::span<const int> directions) {
    if (static_cast<int>(directions.size()) != core_.n_roots())
      throw std::invalid_argument("Cvode::set_root_directions: " + std::to_string(directions.size()) +
                                  " directions for " + std::to_string(core_.n_roots()) + " root functions");
    core_.set_root_directions(directions.data());
  }

  double t_s() const { return core_.t_s(); }  ///< Current time [s].
  /// Current state at t_s() (valid until the next advance_to/reinit).
  std::span<const double> y() const {
    return {core_.y(), static_cast<std::size_t>(core_.size())};
  }
  int size() const { return core_.size(); }
  /// Per root function, after a root return: +1 (g rising), -1 (falling) or 0 (not this one).
  std::span<const int> roots_found() const {
    return {core_.roots_found(), static_cast<std::size_t>(core_.n_roots())};
  }
  long num_steps() const { return core_.num_steps(); }          ///< Internal steps so far.
  long num_rhs_evals() const { return core_.num_rhs_evals(); }  ///< RHS calls so far.
  const CvodeOptions& options() const { return core_.options(); }

  System& system() { return *sys_; }
  const System& system() const { return *sys_; }

 private:
  static int checked_size(const System& s, std::span<const double> y0) {
    const int n = detail::state_size(s);
    if (n <= 0 || static_cast<int>(y0.size()) != n)
      throw std::invalid_argument("Cvode: initial state size " + std::to_string(y0.size()) +
                                  ", system size " + std::to_string(n));
    return n;
  }
  static int roots_of(System& s) {
    if constexpr (detail::HasRoots<System>) return static_cast<int>(s.n_roots());
    else {
      (void)s;
      return 0;
    }
  }
  static void rhs_thunk(void* user, double t, const double* y, double* ydot) {
    static_cast<System*>(user)->rhs(t, y, ydot);
  }
  static detail::RootFn root_thunk() {
    if constexpr (detail::HasRoots<System>)
      return [](void* user, double t, const double* y, double* g) {
        static_cast<System*>(user)->roots(t, y, g);
      };
    else
      return nullptr;
  }

  std::unique_ptr<System> sys_;
  detail::CvodeCore core_;
};

}  // namespace ffibvs::sim
