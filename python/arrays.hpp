// The library's vectors and matrices as numpy float64 arrays (copies, C order).
#pragma once

#include <pybind11/numpy.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <vector>

#include "formtune/models/formation.hpp"
#include "formtune/models/robot.hpp"

namespace formtune::python {

/// Shape (n,).
inline pybind11::array_t<double> to_array(const std::vector<double>& values) {
  pybind11::array_t<double> a(static_cast<pybind11::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), a.mutable_data());
  return a;
}

/// Shape (n,): a formation vector (the triangle's d1 d2 beta xc yc theta, or
/// the 2N variables of N robots), phi, the commands.
template <typename Derived>
pybind11::array_t<double> vector_array(const Eigen::DenseBase<Derived>& v) {
  pybind11::array_t<double> a(static_cast<pybind11::ssize_t>(v.size()));
  for (Eigen::Index k = 0; k < v.size(); ++k) a.mutable_data()[k] = v(k);
  return a;
}

/// Shape (rows, cols), C order.
template <class Matrix>
pybind11::array_t<double> matrix_array(const Matrix& m) {
  pybind11::array_t<double> a(
      {static_cast<pybind11::ssize_t>(m.rows()), static_cast<pybind11::ssize_t>(m.cols())});
  auto out = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index k = 0; k < m.cols(); ++k) out(i, k) = m(i, k);
  return a;
}

/// Shape (N, 5): x, y, psi, u, w of robots 1 … N.
inline pybind11::array_t<double> robots_array(const std::vector<RobotState>& robots) {
  const auto n = static_cast<pybind11::ssize_t>(robots.size());
  pybind11::array_t<double> a({n, pybind11::ssize_t{5}});
  auto m = a.mutable_unchecked<2>();
  for (pybind11::ssize_t i = 0; i < n; ++i)
    for (int k = 0; k < 5; ++k) m(i, k) = robots[static_cast<std::size_t>(i)](k);
  return a;
}

}  // namespace formtune::python
