#include "formtune/controllers/vector_math.hpp"

#include <cmath>

// libmvec (glibc on x86-64) exports its vector functions under the x86-64
// vector ABI names: _ZGVbN2v_* take two doubles in an SSE register,
// _ZGVdN4v_* four in an AVX2 register, and each is an ifunc that picks its
// own kernel for the CPU. CMake defines FORMTUNE_HAVE_LIBMVEC when a program
// links against them (src/CMakeLists.txt).
#if defined(FORMTUNE_HAVE_LIBMVEC)
#include <immintrin.h>
extern "C" {
__m128d _ZGVbN2v_tanh(__m128d);
__m128d _ZGVbN2v_sin(__m128d);
__m128d _ZGVbN2v_cos(__m128d);
__attribute__((target("avx2"))) __m256d _ZGVdN4v_tanh(__m256d);
__attribute__((target("avx2"))) __m256d _ZGVdN4v_sin(__m256d);
__attribute__((target("avx2"))) __m256d _ZGVdN4v_cos(__m256d);
}
#endif

namespace formtune {
namespace {

// The vectors are assembled from scalar loads (_mm*_set_pd), not loaded
// whole: the caller has just written the values one by one, and a wide load
// of several narrow stores cannot be forwarded from the store buffer (it
// waits for them to retire, which cost as much as the vector call saved).
// Padding lanes are 0, so every component goes through the same kernel.

void tanh_scalar(const double* x, double* y) {
  for (int k = 0; k < 6; ++k) y[k] = std::tanh(x[k]);
}
void sin_cos_scalar(const double* x, double* s, double* c) {
  for (int k = 0; k < 3; ++k) {
    s[k] = std::sin(x[k]);
    c[k] = std::cos(x[k]);
  }
}

#if defined(FORMTUNE_HAVE_LIBMVEC)
void tanh_sse(const double* x, double* y) {
  for (int k = 0; k < 6; k += 2) _mm_storeu_pd(y + k, _ZGVbN2v_tanh(_mm_set_pd(x[k + 1], x[k])));
}
void sin_cos_sse(const double* x, double* s, double* c) {
  double s_last[2], c_last[2];
  const __m128d head = _mm_set_pd(x[1], x[0]), last = _mm_set_pd(0.0, x[2]);
  _mm_storeu_pd(s, _ZGVbN2v_sin(head));
  _mm_storeu_pd(c, _ZGVbN2v_cos(head));
  _mm_storeu_pd(s_last, _ZGVbN2v_sin(last));
  _mm_storeu_pd(c_last, _ZGVbN2v_cos(last));
  s[2] = s_last[0];
  c[2] = c_last[0];
}
__attribute__((target("avx2"))) void tanh_avx2(const double* x, double* y) {
  double last[4];
  _mm256_storeu_pd(y, _ZGVdN4v_tanh(_mm256_set_pd(x[3], x[2], x[1], x[0])));
  _mm256_storeu_pd(last, _ZGVdN4v_tanh(_mm256_set_pd(0.0, 0.0, x[5], x[4])));
  y[4] = last[0];
  y[5] = last[1];
}
__attribute__((target("avx2"))) void sin_cos_avx2(const double* x, double* s, double* c) {
  const __m256d v = _mm256_set_pd(0.0, x[2], x[1], x[0]);
  double s4[4], c4[4];
  _mm256_storeu_pd(s4, _ZGVdN4v_sin(v));
  _mm256_storeu_pd(c4, _ZGVdN4v_cos(v));
  for (int k = 0; k < 3; ++k) {
    s[k] = s4[k];
    c[k] = c4[k];
  }
}
#endif

using detail::VectorMathKernel;

/// The kernels this CPU can run, best first, and how many.
struct Kernels {
  VectorMathKernel list[3];
  std::size_t count = 0;
};

Kernels available() {
  Kernels k;
#if defined(FORMTUNE_HAVE_LIBMVEC)
  __builtin_cpu_init();  // may run before the constructors that would do it
  if (__builtin_cpu_supports("avx2"))
    k.list[k.count++] = {&tanh_avx2, &sin_cos_avx2, "libmvec-avx2"};
  k.list[k.count++] = {&tanh_sse, &sin_cos_sse, "libmvec-sse"};
#endif
  k.list[k.count++] = {&tanh_scalar, &sin_cos_scalar, "std"};
  return k;
}

// Found on first use (not at static initialization, whose order across
// translation units is unspecified).
const Kernels& kernels() {
  static const Kernels found = available();
  return found;
}

const VectorMathKernel& chosen() { return kernels().list[0]; }

}  // namespace

Eigen::Matrix<double, 6, 1> tanh_each(const Eigen::Matrix<double, 6, 1>& x) {
  Eigen::Matrix<double, 6, 1> y;
  chosen().tanh6(x.data(), y.data());
  return y;
}

void sin_cos_each(const Eigen::Vector3d& x, Eigen::Vector3d& sin_x, Eigen::Vector3d& cos_x) {
  chosen().sin_cos3(x.data(), sin_x.data(), cos_x.data());
}

const char* vector_math_implementation() { return chosen().name; }

std::span<const detail::VectorMathKernel> detail::vector_math_kernels() {
  return {kernels().list, kernels().count};
}

}  // namespace formtune
