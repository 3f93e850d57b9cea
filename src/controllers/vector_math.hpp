// The control step's elementwise transcendental functions, several values
// per call by glibc's vector math library (libmvec) where it exists: the
// three headings' sin and cos of the continuous-mode step (docs/model.md
// §5.1) and the direct-inverse law's six tanh(U_c - U_r) (§4.4).
//
// Why not the scalar calls: three sincos and six tanh (each an expm1) were
// about 45 % of a `*-di` control step; libmvec computes the sines and cosines
// in one AVX2 call each and the six tanh in two, in under half the time
// (reports/benchmarks/README.md, "Control step"). libmvec documents at most
// 4 ulp for these functions (glibc's scalar ones 1–2 ulp); the closed loop
// resolves nothing near that.
//
// One implementation is chosen per process from the CPU's instruction sets
// (AVX2, else SSE, else the scalar std:: functions where libmvec is
// missing), so on one machine the same input gives the same bits; two
// machines may differ in the last bits, as with glibc's own per-CPU variants.
#pragma once

#include <Eigen/Core>

namespace formtune {

/// tanh of each component.
Eigen::Matrix<double, 6, 1> tanh_each(const Eigen::Matrix<double, 6, 1>& x);

/// sin and cos of each component.
void sin_cos_each(const Eigen::Vector3d& x, Eigen::Vector3d& sin_x, Eigen::Vector3d& cos_x);

/// Which implementation this process uses: "libmvec-avx2", "libmvec-sse" or
/// "std" (scalar).
const char* vector_math_implementation();

}  // namespace formtune
