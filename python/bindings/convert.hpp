#pragma once
// Conversions between NumPy arrays and fixed-size Eigen types with errors that name the
// argument and its shape. Shared by the binding translation units; no numerics here.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <sstream>
#include <string>

namespace vpflip::bindings {

namespace py = pybind11;

inline std::string shape_string(const py::array& a) {
  std::ostringstream os;
  os << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    os << a.shape(i);
    if (a.ndim() == 1 || i + 1 < a.ndim()) os << (i + 1 < a.ndim() ? ", " : ",");
  }
  os << ")";
  return os.str();
}

/// A (Rows, Cols) double matrix from any array-like, or ValueError naming `name`.
/// Cols == 1 accepts a 1-D array of length Rows.
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// `obj` as a C-contiguous double array, or ValueError naming `name` and the type given.
inline DoubleArray to_double_array(const py::handle& obj, const char* name) {
  DoubleArray a;
  try {
    a = DoubleArray::ensure(obj);
  } catch (const py::error_already_set&) {
    a = {};
  }
  if (!a) {
    throw py::value_error(std::string(name) + " must be an array of numbers, got " +
                          std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  }
  return a;
}

template <int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols> to_fixed(const py::handle& obj, const char* name) {
  const DoubleArray a = to_double_array(obj, name);
  Eigen::Matrix<double, Rows, Cols> out;
  const bool vec_ok = Cols == 1 && a.ndim() == 1 && a.shape(0) == Rows;
  const bool mat_ok = a.ndim() == 2 && a.shape(0) == Rows && a.shape(1) == Cols;
  if (!vec_ok && !mat_ok) {
    std::ostringstream os;
    os << name << " must have shape ";
    if (Cols == 1) {
      os << "(" << Rows << ",)";
    } else {
      os << "(" << Rows << ", " << Cols << ")";
    }
    os << ", got shape " << shape_string(a);
    throw py::value_error(os.str());
  }
  const double* p = a.data();
  for (int i = 0; i < Rows; ++i)
    for (int j = 0; j < Cols; ++j) out(i, j) = p[i * Cols + j];
  return out;
}

/// A matrix of any shape from a 2-D array-like (a number is a 1 x 1 matrix), or ValueError
/// naming `name`.
inline Eigen::MatrixXd to_dynamic(const py::handle& obj, const char* name) {
  const DoubleArray a = to_double_array(obj, name);
  if (a.ndim() == 0) return Eigen::MatrixXd::Constant(1, 1, *a.data());
  if (a.ndim() != 2) {
    throw py::value_error(std::string(name) + " must be a 2-D array, got shape " +
                          shape_string(a));
  }
  const Eigen::Index rows = a.shape(0), cols = a.shape(1);
  Eigen::MatrixXd out(rows, cols);
  const double* p = a.data();
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) out(i, j) = p[i * cols + j];
  return out;
}

/// A fresh 2-D NumPy array holding m, whatever its shape (a 1 x 1 or n x 1 matrix stays 2-D).
template <typename Derived>
py::array_t<double> to_numpy_matrix(const Eigen::MatrixBase<Derived>& m) {
  py::array_t<double> a({m.rows(), m.cols()});
  auto r = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) r(i, j) = m(i, j);
  return a;
}

/// A fresh 1-D NumPy array holding v.
template <typename Derived>
py::array_t<double> to_numpy(const Eigen::MatrixBase<Derived>& m) {
  if (m.cols() == 1) {
    py::array_t<double> a(m.rows());
    auto r = a.mutable_unchecked<1>();
    for (Eigen::Index i = 0; i < m.rows(); ++i) r(i) = m(i, 0);
    return a;
  }
  return to_numpy_matrix(m);
}

void bind_model(py::module_& m);
void bind_allocation(py::module_& m);
void bind_riccati(py::module_& m);
void bind_dre(py::module_& m);
void bind_control(py::module_& m);
void bind_plant(py::module_& m);
void bind_sim(py::module_& m);
void bind_support(py::module_& m);

}  // namespace vpflip::bindings
