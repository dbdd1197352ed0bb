// numpy <-> Eigen helpers shared by the binding files.
#pragma once
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cmath>
#include <cstring>
#include <initializer_list>
#include <string>

#include "cdpr/core/status.hpp"
#include "cdpr/core/types.hpp"

namespace cdpr_py {

namespace nb = nanobind;

using Array = nb::ndarray<nb::numpy, double>;                          // an output array
using In1 = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using In2 = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using RowMatX = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A new C-ordered float64 numpy array, zero-filled, owned by Python.
inline Array new_array(std::initializer_list<size_t> shape) {
  size_t count = 1;
  for (size_t s : shape) count *= s;
  double* data = new double[count > 0 ? count : 1]();
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<double*>(p); });
  return Array(data, shape, owner);
}

inline double* data(Array& a) { return static_cast<double*>(a.data()); }

inline cdpr::VecX to_vec(const In1& a) { return Eigen::Map<const cdpr::VecX>(a.data(), a.shape(0)); }
inline cdpr::VecN row_n(const In2& a, size_t k) {
  return Eigen::Map<const cdpr::VecN>(a.data() + k * a.shape(1), a.shape(1));
}
inline cdpr::VecX row_x(const In2& a, size_t k) {
  return Eigen::Map<const cdpr::VecX>(a.data() + k * a.shape(1), a.shape(1));
}

// Copies a column-major Eigen matrix into a C-ordered block of memory.
template <typename M>
void store(const M& m, double* out) {
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) out[r * m.cols() + c] = m(r, c);
}

// Read-only numpy views of the storage a bound result owns (`owner`, the result's Python object,
// is kept alive by the view): no copy.
template <typename Scalar = double>
using View1 = nb::ndarray<nb::numpy, const Scalar, nb::ndim<1>>;
template <typename Scalar = double>
using View2 = nb::ndarray<nb::numpy, const Scalar, nb::ndim<2>>;

template <typename V>
View1<typename V::Scalar> vector_view(const V& v, nb::handle owner) {
  return View1<typename V::Scalar>(v.data(), {static_cast<size_t>(v.size())}, owner);
}

// The columns of a column-major matrix (one per vertex, pose, candidate) as the rows of a
// (cols, rows) C-ordered view: the same memory read the other way round.
template <typename M>
View2<typename M::Scalar> columns_as_rows(const M& m, nb::handle owner) {
  return View2<typename M::Scalar>(m.data(), {static_cast<size_t>(m.cols()), static_cast<size_t>(m.rows())}, owner);
}

// A column-major matrix as a (rows, cols) view in Fortran order.
template <typename M>
View2<typename M::Scalar> matrix_view(const M& m, nb::handle owner) {
  return View2<typename M::Scalar>(m.data(), {static_cast<size_t>(m.rows()), static_cast<size_t>(m.cols())}, owner,
                                   {1, static_cast<int64_t>(m.rows())});
}

[[noreturn]] inline void raise_value(const std::string& message) { throw nb::value_error(message.c_str()); }

}  // namespace cdpr_py
