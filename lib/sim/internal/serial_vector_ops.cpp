// Optimised serial N_Vector kernels: see serial_vector_ops.hpp. Each kernel below does what the
// SUNDIALS 6.4 serial kernel of the same name does, operation for operation, so that results
// are identical bit for bit; only the code generation differs.
#include "sim/internal/serial_vector_ops.hpp"

#include <nvector/nvector_serial.h>

#include <cmath>

namespace ffibvs::sim::internal {
namespace {

using Index = sunindextype;

inline Index len(N_Vector v) { return NV_LENGTH_S(v); }
inline double* data(N_Vector v) { return NV_DATA_S(v); }

// y <- a x + y, with SUNDIALS' a = +-1 special cases.
void axpy(double a, N_Vector x, N_Vector y) {
  const Index n = len(x);
  const double* xd = data(x);
  double* yd = data(y);
  if (a == 1.0) {
    for (Index i = 0; i < n; ++i) yd[i] += xd[i];
  } else if (a == -1.0) {
    for (Index i = 0; i < n; ++i) yd[i] -= xd[i];
  } else {
    for (Index i = 0; i < n; ++i) yd[i] += a * xd[i];
  }
}

// z = a x + b y. The case order is SUNDIALS': each case fixes the rounding of the result.
void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  if (b == 1.0 && z == y) return axpy(a, x, y);
  if (a == 1.0 && z == x) return axpy(b, y, x);
  const Index n = len(x);
  const double* xd = data(x);
  const double* yd = data(y);
  double* zd = data(z);
  if (a == 1.0 && b == 1.0) {
    for (Index i = 0; i < n; ++i) zd[i] = xd[i] + yd[i];
    return;
  }
  if (a == 1.0 && b == -1.0) {
    for (Index i = 0; i < n; ++i) zd[i] = xd[i] - yd[i];
    return;
  }
  if (a == -1.0 && b == 1.0) {
    for (Index i = 0; i < n; ++i) zd[i] = yd[i] - xd[i];
    return;
  }
  if (a == 1.0) {  // z = b y + x
    for (Index i = 0; i < n; ++i) zd[i] = b * yd[i] + xd[i];
    return;
  }
  if (b == 1.0) {  // z = a x + y
    for (Index i = 0; i < n; ++i) zd[i] = a * xd[i] + yd[i];
    return;
  }
  if (a == -1.0) {  // z = b y - x
    for (Index i = 0; i < n; ++i) zd[i] = b * yd[i] - xd[i];
    return;
  }
  if (b == -1.0) {  // z = a x - y
    for (Index i = 0; i < n; ++i) zd[i] = a * xd[i] - yd[i];
    return;
  }
  if (a == b) {
    for (Index i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
    return;
  }
  if (a == -b) {
    for (Index i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
    return;
  }
  for (Index i = 0; i < n; ++i) zd[i] = (a * xd[i]) + (b * yd[i]);
}

void constant(double c, N_Vector z) {
  const Index n = len(z);
  double* zd = data(z);
  for (Index i = 0; i < n; ++i) zd[i] = c;
}

void prod(N_Vector x, N_Vector y, N_Vector z) {
  const Index n = len(x);
  const double* xd = data(x);
  const double* yd = data(y);
  double* zd = data(z);
  for (Index i = 0; i < n; ++i) zd[i] = xd[i] * yd[i];
}

void divide(N_Vector x, N_Vector y, N_Vector z) {
  const Index n = len(x);
  const double* xd = data(x);
  const double* yd = data(y);
  double* zd = data(z);
  for (Index i = 0; i < n; ++i) zd[i] = xd[i] / yd[i];
}

void scale(double c, N_Vector x, N_Vector z) {
  const Index n = len(x);
  double* zd = data(z);
  if (z == x) {
    for (Index i = 0; i < n; ++i) zd[i] *= c;
    return;
  }
  const double* xd = data(x);
  if (c == 1.0) {
    for (Index i = 0; i < n; ++i) zd[i] = xd[i];
  } else if (c == -1.0) {
    for (Index i = 0; i < n; ++i) zd[i] = -xd[i];
  } else {
    for (Index i = 0; i < n; ++i) zd[i] = c * xd[i];
  }
}

void absolute(N_Vector x, N_Vector z) {
  const Index n = len(x);
  const double* xd = data(x);
  double* zd = data(z);
  for (Index i = 0; i < n; ++i) zd[i] = std::fabs(xd[i]);
}

void inv(N_Vector x, N_Vector z) {
  const Index n = len(x);
  const double* xd = data(x);
  double* zd = data(z);
  for (Index i = 0; i < n; ++i) zd[i] = 1.0 / xd[i];
}

void add_const(N_Vector x, double b, N_Vector z) {
  const Index n = len(x);
  const double* xd = data(x);
  double* zd = data(z);
  for (Index i = 0; i < n; ++i) zd[i] = xd[i] + b;
}

double dot(N_Vector x, N_Vector y) {
  const Index n = len(x);
  const double* xd = data(x);
  const double* yd = data(y);
  double sum = 0.0;
  for (Index i = 0; i < n; ++i) sum += xd[i] * yd[i];
  return sum;
}

double max_norm(N_Vector x) {
  const Index n = len(x);
  const double* xd = data(x);
  double max = 0.0;
  for (Index i = 0; i < n; ++i)
    if (std::fabs(xd[i]) > max) max = std::fabs(xd[i]);
  return max;
}

double wsqr_sum(N_Vector x, N_Vector w) {
  const Index n = len(x);
  const double* xd = data(x);
  const double* wd = data(w);
  double sum = 0.0;
  for (Index i = 0; i < n; ++i) {
    const double p = xd[i] * wd[i];
    sum += p * p;
  }
  return sum;
}

double wsqr_sum_mask(N_Vector x, N_Vector w, N_Vector id) {
  const Index n = len(x);
  const double* xd = data(x);
  const double* wd = data(w);
  const double* idd = data(id);
  double sum = 0.0;
  for (Index i = 0; i < n; ++i) {
    if (idd[i] > 0.0) {
      const double p = xd[i] * wd[i];
      sum += p * p;
    }
  }
  return sum;
}

// SUNRsqrt: 0 for a non-positive argument.
inline double rsqrt(double x) { return x <= 0.0 ? 0.0 : std::sqrt(x); }

double wrms_norm(N_Vector x, N_Vector w) { return rsqrt(wsqr_sum(x, w) / static_cast<double>(len(x))); }

double wrms_norm_mask(N_Vector x, N_Vector w, N_Vector id) {
  return rsqrt(wsqr_sum_mask(x, w, id) / static_cast<double>(len(x)));
}

double minimum(N_Vector x) {
  const Index n = len(x);
  const double* xd = data(x);
  double m = xd[0];
  for (Index i = 1; i < n; ++i)
    if (xd[i] < m) m = xd[i];
  return m;
}

double wl2_norm(N_Vector x, N_Vector w) { return rsqrt(wsqr_sum(x, w)); }

double l1_norm(N_Vector x) {
  const Index n = len(x);
  const double* xd = data(x);
  double sum = 0.0;
  for (Index i = 0; i < n; ++i) sum += std::fabs(xd[i]);
  return sum;
}

void compare(double c, N_Vector x, N_Vector z) {
  const Index n = len(x);
  const double* xd = data(x);
  double* zd = data(z);
  for (Index i = 0; i < n; ++i) zd[i] = std::fabs(xd[i]) >= c ? 1.0 : 0.0;
}

sunbooleantype inv_test(N_Vector x, N_Vector z) {
  const Index n = len(x);
  const double* xd = data(x);
  double* zd = data(z);
  sunbooleantype no_zero = SUNTRUE;
  for (Index i = 0; i < n; ++i) {
    if (xd[i] == 0.0)
      no_zero = SUNFALSE;
    else
      zd[i] = 1.0 / xd[i];
  }
  return no_zero;
}

sunbooleantype constr_mask(N_Vector c, N_Vector x, N_Vector m) {
  const Index n = len(x);
  const double* cd = data(c);
  const double* xd = data(x);
  double* md = data(m);
  bool violated = false;
  for (Index i = 0; i < n; ++i) {
    md[i] = 0.0;
    if (cd[i] == 0.0) continue;
    if ((std::fabs(cd[i]) > 1.5 && xd[i] * cd[i] <= 0.0) || (std::fabs(cd[i]) > 0.5 && xd[i] * cd[i] < 0.0)) {
      md[i] = 1.0;
      violated = true;
    }
  }
  return violated ? SUNFALSE : SUNTRUE;
}

double min_quotient(N_Vector num, N_Vector denom) {
  const Index n = len(num);
  const double* nd = data(num);
  const double* dd = data(denom);
  bool first = true;
  double m = SUN_BIG_REAL;
  for (Index i = 0; i < n; ++i) {
    if (dd[i] == 0.0) continue;
    const double q = nd[i] / dd[i];
    if (first) {
      m = q;
      first = false;
    } else if (!(m < q)) {  // SUNMIN(m, q) = m < q ? m : q
      m = q;
    }
  }
  return m;
}

}  // namespace

void install_serial_vector_ops(N_Vector v) {
  if (v == nullptr || v->ops == nullptr || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL) return;
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = &linear_sum;
  ops->nvconst = &constant;
  ops->nvprod = &prod;
  ops->nvdiv = &divide;
  ops->nvscale = &scale;
  ops->nvabs = &absolute;
  ops->nvinv = &inv;
  ops->nvaddconst = &add_const;
  ops->nvdotprod = &dot;
  ops->nvmaxnorm = &max_norm;
  ops->nvwrmsnorm = &wrms_norm;
  ops->nvwrmsnormmask = &wrms_norm_mask;
  ops->nvmin = &minimum;
  ops->nvwl2norm = &wl2_norm;
  ops->nvl1norm = &l1_norm;
  ops->nvcompare = &compare;
  ops->nvinvtest = &inv_test;
  ops->nvconstrmask = &constr_mask;
  ops->nvminquotient = &min_quotient;
  // The local reductions: for a serial vector they are the global ones.
  ops->nvdotprodlocal = &dot;
  ops->nvmaxnormlocal = &max_norm;
  ops->nvminlocal = &minimum;
  ops->nvl1normlocal = &l1_norm;
  ops->nvinvtestlocal = &inv_test;
  ops->nvconstrmasklocal = &constr_mask;
  ops->nvminquotientlocal = &min_quotient;
  ops->nvwsqrsumlocal = &wsqr_sum;
  ops->nvwsqrsummasklocal = &wsqr_sum_mask;
}

}  // namespace ffibvs::sim::internal
