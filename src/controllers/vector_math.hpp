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
#include <span>
#include <type_traits>

namespace formtune {

/// tanh of each component.
Eigen::Matrix<double, 6, 1> tanh_each(const Eigen::Matrix<double, 6, 1>& x);

/// sin and cos of each component.
void sin_cos_each(const Eigen::Vector3d& x, Eigen::Vector3d& sin_x, Eigen::Vector3d& cos_x);

// The same on a scalar S: double, or a ceres::Jet over double, whose values
// come from the vector calls above and whose parts follow Ceres's own rules
// (tanh' = (1 - tanh^2) x', sin' = cos x', cos' = -sin x'), so that a
// dual-number pass (the gradient's) keeps the simulator's values bit for bit.

/// tanh_each on S.
template <typename S>
Eigen::Matrix<S, 6, 1> tanh_each(const Eigen::Matrix<S, 6, 1>& x) {
  if constexpr (std::is_same_v<S, double>) {
    return tanh_each(Eigen::Matrix<double, 6, 1>(x));
  } else {
    static_assert(std::is_same_v<decltype(S::a), double>, "a Jet over double");
    Eigen::Matrix<double, 6, 1> values;
    for (int k = 0; k < 6; ++k) values(k) = x(k).a;
    const Eigen::Matrix<double, 6, 1> t = tanh_each(values);
    Eigen::Matrix<S, 6, 1> y;
    for (int k = 0; k < 6; ++k) {
      y(k) = (1.0 - t(k) * t(k)) * x(k);
      y(k).a = t(k);
    }
    return y;
  }
}

/// sin_cos_each on S.
template <typename S>
void sin_cos_each(const S (&x)[3], S (&sin_x)[3], S (&cos_x)[3]) {
  Eigen::Vector3d values, s, c;
  for (int i = 0; i < 3; ++i) {
    if constexpr (std::is_same_v<S, double>) {
      values(i) = x[i];
    } else {
      static_assert(std::is_same_v<decltype(S::a), double>, "a Jet over double");
      values(i) = x[i].a;
    }
  }
  sin_cos_each(values, s, c);
  for (int i = 0; i < 3; ++i) {
    if constexpr (std::is_same_v<S, double>) {
      sin_x[i] = s(i);
      cos_x[i] = c(i);
    } else {
      sin_x[i] = c(i) * x[i];
      sin_x[i].a = s(i);
      cos_x[i] = -s(i) * x[i];
      cos_x[i].a = c(i);
    }
  }
}

/// Which implementation this process uses: "libmvec-avx2", "libmvec-sse" or
/// "std" (scalar).
const char* vector_math_implementation();

namespace detail {
/// One implementation of the two vector functions (6 tanh; 3 sin and cos).
struct VectorMathKernel {
  void (*tanh6)(const double* x, double* y);
  void (*sin_cos3)(const double* x, double* sin_x, double* cos_x);
  const char* name;
};
/// Every kernel this build can run on this CPU, the one the functions above
/// use first: the tests hold each of them (a CPU without AVX2 gets the SSE
/// kernels, one without libmvec the scalar ones) to the same contract.
std::span<const VectorMathKernel> vector_math_kernels();
}  // namespace detail

}  // namespace formtune
