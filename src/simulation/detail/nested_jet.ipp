// Mixed arithmetic of a nested dual number ceres::Jet<ceres::Jet<double, M>, N>
// with a plain double (internal to formtune_simulation; included only by the
// sources that instantiate the laws on nested Jets, so not an installed
// header).
//
// The exact gradient of the tuning cost in continuous mode differentiates
// the continuous-mode right-hand side, which itself takes the time
// derivative of the outer law by a one-direction Jet (docs/model.md §5.1):
// a Jet over Jets. Ceres defines Jet<T, N> op T, but the laws write
// constants as double (`/ 3.0`, `sgn * v`), which for T = Jet<double, M> does
// not deduce. These overloads promote the double to T; they live in namespace
// ceres so that argument-dependent lookup finds them from the templated laws.
#pragma once

#include <ceres/jet.h>

namespace ceres {

template <int M, int N>
inline Jet<Jet<double, M>, N> operator+(const Jet<Jet<double, M>, N>& f, double s) {
  return f + Jet<double, M>(s);
}
template <int M, int N>
inline Jet<Jet<double, M>, N> operator+(double s, const Jet<Jet<double, M>, N>& f) {
  return Jet<double, M>(s) + f;
}
template <int M, int N>
inline Jet<Jet<double, M>, N> operator-(const Jet<Jet<double, M>, N>& f, double s) {
  return f - Jet<double, M>(s);
}
template <int M, int N>
inline Jet<Jet<double, M>, N> operator-(double s, const Jet<Jet<double, M>, N>& f) {
  return Jet<double, M>(s) - f;
}
template <int M, int N>
inline Jet<Jet<double, M>, N> operator*(const Jet<Jet<double, M>, N>& f, double s) {
  return f * Jet<double, M>(s);
}
template <int M, int N>
inline Jet<Jet<double, M>, N> operator*(double s, const Jet<Jet<double, M>, N>& f) {
  return Jet<double, M>(s) * f;
}
template <int M, int N>
inline Jet<Jet<double, M>, N> operator/(const Jet<Jet<double, M>, N>& f, double s) {
  return f / Jet<double, M>(s);
}
template <int M, int N>
inline Jet<Jet<double, M>, N> operator/(double s, const Jet<Jet<double, M>, N>& f) {
  return Jet<double, M>(s) / f;
}

/// |x| with the sign taken from the value: Ceres's abs of a Jet over Jets
/// differentiates the sign as well (a Dirac delta, NaN at x = 0 exactly,
/// where the outer SMC surface and the sigmoid start: z_F = 0 and
/// theta~ = 0 at t = 0). Here the sign is a constant: exact away from 0, the
/// one-sided (+) derivative at 0.
template <int M, int N>
inline Jet<Jet<double, M>, N> abs(const Jet<Jet<double, M>, N>& f) {
  return f.a.a < 0.0 ? -f : f;
}

}  // namespace ceres
