#include "sim/cvode_integrator.hpp"

#include "sim/internal/serial_vector_ops.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <exception>
#include <vector>

#include "core/error.hpp"

namespace ffibvs::sim {

void CvodeOptions::validate(std::string_view prefix) const {
  if (method != Adams && method != Bdf)
    throw InvalidParameter(check::join_key(prefix, "method"), std::to_string(static_cast<int>(method)),
                           "Adams or Bdf");
  // Bounds CVODE can work with: a tolerance below double precision or a step so short that a
  // control period needs more than max_steps steps would fail inside CVODE, naming no key.
  check::closed(prefix, "rtol", rtol, 1e-15, 1.0);
  check::positive(prefix, "atol", atol);
  check::closed(prefix, "max_step_s", max_step_s, 1e-6, 10.0);
  if (max_steps < 1)
    throw InvalidParameter(check::join_key(prefix, "max_steps"), std::to_string(max_steps),
                           "an integer >= 1");
}

namespace detail {

struct CvodeCore::Impl {
  int n = 0;
  int n_roots = 0;
  RhsFn rhs = nullptr;
  RootFn roots = nullptr;
  void* user = nullptr;
  CvodeOptions options;
  double t = 0.0;

  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  void* mem = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  SUNNonlinearSolver NLS = nullptr;
  std::vector<int> roots_found;
  std::string last_message;            // CVODE's last error/warning text (captured, not printed)
  std::exception_ptr pending;          // an exception thrown by the user's rhs/roots

  ~Impl() {
    if (mem) CVodeFree(&mem);
    if (NLS) SUNNonlinSolFree(NLS);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }

  double t_target = 0.0;  // time requested by the current advance_to (for messages)

  /// Throws CvodeError when flag < 0 (or, for a user exception, rethrows that).
  void check(int flag, const char* function) {
    if (flag >= 0) return;
    if (pending) {
      std::exception_ptr e = pending;
      pending = nullptr;
      std::rethrow_exception(e);
    }
    char* raw = CVodeGetReturnFlagName(flag);
    std::string name = raw ? raw : "CV_UNKNOWN";
    std::free(raw);
    std::string what = std::string("CVODE ") + function + " failed with " + name + " (" +
                       std::to_string(flag) + ") advancing from t = " + check::fmt(t) +
                       " s to " + check::fmt(t_target) + " s";
    if (!last_message.empty()) what += ": " + last_message;
    throw CvodeError(flag, name, what);
  }
};

namespace {

int rhs_cb(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
  auto* im = static_cast<CvodeCore::Impl*>(data);
  // After a user exception, fail every later call too: CVODE's fixed-point path treats a failed
  // evaluation as a convergence failure and would otherwise retry with smaller steps.
  if (im->pending) return -1;
  try {
    im->rhs(im->user, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  } catch (...) {
    im->pending = std::current_exception();
    return -1;  // unrecoverable: CVode returns CV_RHSFUNC_FAIL / CV_FIRST_RHSFUNC_ERR
  }
  return 0;
}

int root_cb(sunrealtype t, N_Vector y, sunrealtype* g, void* data) {
  auto* im = static_cast<CvodeCore::Impl*>(data);
  if (im->pending) return -1;
  try {
    im->roots(im->user, t, N_VGetArrayPointer(y), g);
  } catch (...) {
    im->pending = std::current_exception();
    return -1;  // CV_RTFUNC_FAIL
  }
  return 0;
}

void error_cb(int /*error_code*/, const char* module, const char* function, char* msg, void* data) {
  auto* im = static_cast<CvodeCore::Impl*>(data);
  im->last_message = std::string(module ? module : "") + "::" + (function ? function : "") + ": " +
                     (msg ? msg : "");
}

}  // namespace

CvodeCore::CvodeCore(int n_states, int n_roots, RhsFn rhs, RootFn roots, void* user,
                     const CvodeOptions& options, double t0_s, const double* y0)
    : impl_(std::make_unique<Impl>()) {
  options.validate("cvode");
  check::finite("cvode", "t0_s", t0_s);
  if (n_roots < 0 || (n_roots > 0 && roots == nullptr))
    throw std::invalid_argument("Cvode: root functions declared without roots()");
  Impl& im = *impl_;
  im.n = n_states;
  im.n_roots = n_roots;
  im.rhs = rhs;
  im.roots = roots;
  im.user = user;
  im.options = options;
  im.t = t0_s;
  im.roots_found.assign(static_cast<std::size_t>(n_roots > 0 ? n_roots : 1), 0);

  if (SUNContext_Create(nullptr, &im.ctx) != 0 || !im.ctx)
    throw CvodeError(CV_MEM_FAIL, "CV_MEM_FAIL", "SUNContext_Create failed");
  im.y = N_VNew_Serial(n_states, im.ctx);
  if (!im.y) throw CvodeError(CV_MEM_FAIL, "CV_MEM_FAIL", "N_VNew_Serial failed");
  // Before CVodeInit: CVODE and the nonlinear solver clone their vectors (and this table) from y.
  if (options.fast_vector_ops) internal::install_serial_vector_ops(im.y);
  double* yd = N_VGetArrayPointer(im.y);
  for (int i = 0; i < n_states; ++i) yd[i] = y0[i];

  im.mem = CVodeCreate(options.method == CvodeOptions::Bdf ? CV_BDF : CV_ADAMS, im.ctx);
  if (!im.mem) throw CvodeError(CV_MEM_FAIL, "CV_MEM_FAIL", "CVodeCreate failed");
  im.check(CVodeSetErrHandlerFn(im.mem, &error_cb, &im), "CVodeSetErrHandlerFn");
  im.check(CVodeInit(im.mem, &rhs_cb, t0_s, im.y), "CVodeInit");
  im.check(CVodeSetUserData(im.mem, &im), "CVodeSetUserData");
  im.check(CVodeSStolerances(im.mem, options.rtol, options.atol), "CVodeSStolerances");
  im.check(CVodeSetMaxStep(im.mem, options.max_step_s), "CVodeSetMaxStep");
  im.check(CVodeSetMaxNumSteps(im.mem, options.max_steps), "CVodeSetMaxNumSteps");
  if (options.method == CvodeOptions::Bdf) {
    im.A = SUNDenseMatrix(n_states, n_states, im.ctx);
    if (!im.A) throw CvodeError(CV_MEM_FAIL, "CV_MEM_FAIL", "SUNDenseMatrix failed");
    im.LS = SUNLinSol_Dense(im.y, im.A, im.ctx);
    if (!im.LS) throw CvodeError(CV_MEM_FAIL, "CV_MEM_FAIL", "SUNLinSol_Dense failed");
    im.check(CVodeSetLinearSolver(im.mem, im.LS, im.A), "CVodeSetLinearSolver");
  } else {
    im.NLS = SUNNonlinSol_FixedPoint(im.y, 0, im.ctx);
    if (!im.NLS) throw CvodeError(CV_MEM_FAIL, "CV_MEM_FAIL", "SUNNonlinSol_FixedPoint failed");
    im.check(CVodeSetNonlinearSolver(im.mem, im.NLS), "CVodeSetNonlinearSolver");
  }
  if (n_roots > 0) {
    im.check(CVodeRootInit(im.mem, n_roots, &root_cb), "CVodeRootInit");
    im.check(CVodeSetNoInactiveRootWarn(im.mem), "CVodeSetNoInactiveRootWarn");
  }
}

CvodeCore::~CvodeCore() = default;
CvodeCore::CvodeCore(CvodeCore&&) noexcept = default;
CvodeCore& CvodeCore::operator=(CvodeCore&&) noexcept = default;

namespace {
constexpr double kFarStopTime_s = 1e300;  // "no stop time" (see reinit)
constexpr double kReinitStepFraction = 0.1;
}  // namespace

AdvanceResult CvodeCore::advance_to(double t_stop, StopMode mode) {
  Impl& im = *impl_;
  if (!std::isfinite(t_stop) || t_stop < im.t)
    throw std::invalid_argument("Cvode::advance_to(" + check::fmt(t_stop) +
                                "): must be finite and >= current time " + check::fmt(im.t));
  im.t_target = t_stop;
  AdvanceResult r;
  if (t_stop == im.t) {
    r.t_s = im.t;
    return r;
  }
  // CVODE may already be past t_stop internally (after a root return, or in Interpolate mode,
  // it stands at the end of the step that holds t_stop); the answer is then interpolated inside
  // that step and no stop time is needed (CVodeSetStopTime would refuse a time behind it).
  if (mode == StopMode::Exact) {
    sunrealtype tn = im.t;
    im.check(CVodeGetCurrentTime(im.mem, &tn), "CVodeGetCurrentTime");
    if (t_stop > tn) im.check(CVodeSetStopTime(im.mem, t_stop), "CVodeSetStopTime");
  }
  for (;;) {
    sunrealtype tret = im.t;
    const int flag = CVode(im.mem, t_stop, im.y, &tret, CV_NORMAL);
    im.check(flag, "CVode");
    if (flag == CV_ROOT_RETURN) {
      im.check(CVodeGetRootInfo(im.mem, im.roots_found.data()), "CVodeGetRootInfo");
      im.t = tret;
      r.root_found = true;
      r.t_s = tret;
      for (int i = 0; i < im.n_roots; ++i)
        if (im.roots_found[static_cast<std::size_t>(i)] != 0) {
          r.root_index = i;
          break;
        }
      return r;
    }
    // An older stop time (left set by a root return in Exact mode) can end an Interpolate call
    // early: CVODE has just cleared it, so go on.
    if (flag == CV_TSTOP_RETURN && tret < t_stop) continue;
    break;
  }
  for (int& f : im.roots_found) f = 0;
  im.t = t_stop;  // CVODE returns tret == t_stop (tstop return or interpolation at tout)
  r.t_s = t_stop;
  return r;
}

void CvodeCore::set_root_directions(const int* directions) {
  Impl& im = *impl_;
  std::vector<int> d(directions, directions + im.n_roots);  // CVODE copies it (CVodeSetRootDirection)
  im.check(CVodeSetRootDirection(im.mem, d.data()), "CVodeSetRootDirection");
}

void CvodeCore::reinit(double t_s, const double* y) {
  Impl& im = *impl_;
  check::finite("cvode", "t_s", t_s);
  im.t_target = t_s;
  double* yd = N_VGetArrayPointer(im.y);
  for (int i = 0; i < im.n; ++i) yd[i] = y[i];
  im.t = t_s;
  // Start the new segment with a fraction of the last step instead of CVODE's own estimate
  // (which costs several right-hand-side evaluations): after a jump in the right-hand side the
  // solution is as smooth as before, only the history is gone, so order 1 with 0.1 h_last passes
  // the error test almost always (and CVODE's error test still guards it). Measured on a landing:
  // 5 % fewer instructions; model B's heave error over 300 s 0.32 mm against 0.27 mm with CVODE's
  // estimate (0.3 h_last: 1.05 mm, so not more).
  sunrealtype h_last = 0.0;
  im.check(CVodeGetLastStep(im.mem, &h_last), "CVodeGetLastStep");
  im.check(CVodeSetInitStep(im.mem, h_last > 0.0 ? kReinitStepFraction * h_last : 0.0), "CVodeSetInitStep");
  im.check(CVodeReInit(im.mem, t_s, im.y), "CVodeReInit");
  // CVodeReInit keeps a stop time set before it (SUNDIALS 6.4 has no CVodeClearStopTime); one at
  // or behind t_s would make the next Interpolate call fail with CV_ILL_INPUT. A stop time far
  // beyond any simulated time is equivalent to none (an Exact call sets its own).
  im.check(CVodeSetStopTime(im.mem, kFarStopTime_s), "CVodeSetStopTime");
  for (int& f : im.roots_found) f = 0;
}

double CvodeCore::t_s() const { return impl_->t; }
const double* CvodeCore::y() const { return N_VGetArrayPointer(impl_->y); }
int CvodeCore::size() const { return impl_->n; }
int CvodeCore::n_roots() const { return impl_->n_roots; }
const int* CvodeCore::roots_found() const { return impl_->roots_found.data(); }
const CvodeOptions& CvodeCore::options() const { return impl_->options; }

long CvodeCore::num_steps() const {
  long n = 0;
  CVodeGetNumSteps(impl_->mem, &n);
  return n;
}

long CvodeCore::num_rhs_evals() const {
  long n = 0;
  CVodeGetNumRhsEvals(impl_->mem, &n);
  return n;
}

}  // namespace detail
}  // namespace ffibvs::sim
