#pragma once
/// \file serial_vector_ops.hpp
/// Optimised kernels for SUNDIALS' serial N_Vector (internal to lib/sim).
///
/// Debian 12's libsundials 6.4.1 is compiled without optimisation: its serial vector kernels
/// keep every local on the stack (objdump of N_VWSqrSumLocal_Serial shows it), and they were
/// half of the instructions of a closed-loop landing. install_serial_vector_ops() replaces the
/// kernels in one vector's operation table with copies built with the rest of ffibvs. Every
/// kernel does the same IEEE operations in the same order as SUNDIALS' own, including the
/// special cases of N_VLinearSum and N_VScale (a * (x + y) when a == b, for instance), so a run
/// gives the same numbers bit for bit with or without them (test
/// SerialVectorOps.SameBitsAsSundials, and World.FastVectorOpsChangeNothing over whole
/// landings). The file is compiled with -ffp-contract=off so that no target flag can fuse a
/// multiply and an add.
///
/// CVODE and the nonlinear solvers clone their work vectors from the state vector, and a clone
/// copies the operation table: installing the kernels on the state vector before CVodeInit is
/// enough. The fused and vector-array operations stay unset, as in a default serial vector;
/// SUNDIALS then composes them from the kernels below, which gives the same arithmetic.

#include <sundials/sundials_nvector.h>

namespace ffibvs::sim::internal {

/// Replaces the data kernels of serial vector v's operation table (linear sum, scale, norms,
/// ...). v must be an N_Vector created by N_VNew_Serial; other vector kinds are left alone.
void install_serial_vector_ops(N_Vector v);

}  // namespace ffibvs::sim::internal
