// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// `derivative`: derivatives up to 4th order of gridded data along x (rows) or t (columns) by finite
/// differences, the FFT (periodic grids) or PDE-FIND's local polynomial fits.

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include <Eigen/Core>
#include <Eigen/QR>
#include <unsupported/Eigen/FFT>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>

namespace ctrlkit::identification::pde {

/// How derivatives are taken.
enum class DerivativeMethod {
  finite_difference,  ///< 2nd-order accurate stencils (central inside, one-sided at the edges)
  spectral,           ///< multiply the DFT by (i k)^order: periodic grids only (one period, no repeat)
  polynomial,         ///< PDE-FIND's local polynomial: least-squares fit over a window, differentiated
};

/// The axis of a field matrix: x = rows, t = columns.
enum class Axis { x, t };

/// A differentiation scheme along one axis.
struct Differentiation {
  DerivativeMethod method = DerivativeMethod::finite_difference;  ///< the scheme
  /// finite differences only: if true, points whose central stencil leaves the grid are not
  /// computed (see `margin`); if false, they take one-sided 2nd-order stencils of order + 2 points.
  bool interior_only = false;
  int degree = 5;      ///< polynomial: degree p of the fit (>= the derivative order, < window)
  int half_width = 5;  ///< polynomial: the window is the 2 half_width + 1 points centred on the point

  /// Points lost at each end of the axis for derivatives up to `max_order`: 0 for spectral and
  /// one-sided finite differences, ceil(max_order / 2) for interior finite differences, half_width
  /// for the polynomial.
  [[nodiscard]] Eigen::Index margin(int max_order) const noexcept {
    switch (method) {
      case DerivativeMethod::finite_difference:
        return interior_only ? (max_order + 1) / 2 : 0;
      case DerivativeMethod::spectral:
        return 0;
      case DerivativeMethod::polynomial:
        return half_width;
    }
    return 0;
  }
};

namespace detail {

/// Fornberg's weights: c(j, k) is the weight of f(nodes_j) in the k-th derivative at z, k = 0..m,
/// exact for polynomials of degree < nodes.size() (B. Fornberg, Math. Comp. 51, 1988).
template <class CompiledOnUse = void>
on_use_t<Eigen::MatrixXd, CompiledOnUse> fornberg_weights(
    const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& nodes, double z, int m) {
  const Eigen::Index n = nodes.size();
  on_use_t<Eigen::MatrixXd, CompiledOnUse> c = on_use_t<Eigen::MatrixXd, CompiledOnUse>::Zero(n, m + 1);
  double c1 = 1.0, c4 = nodes(0) - z;
  c(0, 0) = 1.0;
  for (Eigen::Index i = 1; i < n; ++i) {
    const int mn = int(std::min<Eigen::Index>(i, m));
    double c2 = 1.0;
    const double c5 = c4;
    c4 = nodes(i) - z;
    for (Eigen::Index j = 0; j < i; ++j) {
      const double c3 = nodes(i) - nodes(j);
      c2 *= c3;
      if (j == i - 1) {
        for (int k = mn; k >= 1; --k) c(i, k) = c1 * (k * c(i - 1, k - 1) - c5 * c(i - 1, k)) / c2;
        c(i, 0) = -c1 * c5 * c(i - 1, 0) / c2;
      }
      for (int k = mn; k >= 1; --k) c(j, k) = (c4 * c(j, k) - k * c(j, k - 1)) / c3;
      c(j, 0) = c4 * c(j, 0) / c3;
    }
    c1 = c2;
  }
  return c;
}

/// Weights w_{-h..h} of the polynomial derivative at the centre of a 2h+1 window: the order-th
/// derivative at 0 of the degree-p least-squares fit, for unit spacing (divide by step^order).
template <class CompiledOnUse = void>
on_use_t<Eigen::VectorXd, CompiledOnUse> polynomial_weights(int half, int degree, int order) {
  const int n = 2 * half + 1;
  // Offsets scaled to [-1, 1] keep the Vandermonde matrix well conditioned.
  on_use_t<Eigen::MatrixXd, CompiledOnUse> a(n, degree + 1);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k <= degree; ++k) a(i, k) = std::pow(double(i - half) / double(half), k);
  const on_use_t<Eigen::MatrixXd, CompiledOnUse> pinv =
      a.colPivHouseholderQr().solve(on_use_t<Eigen::MatrixXd, CompiledOnUse>::Identity(n, n));
  double factorial = 1.0;
  for (int k = 2; k <= order; ++k) factorial *= double(k);
  return pinv.row(order).transpose() * (factorial / std::pow(double(half), order));
}

/// out += w_j f.middleRows(first + j, out.rows()) for j = 0..w.size()-1.
template <class CompiledOnUse = void>
void apply_stencil(const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& f,
                   const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& w, Eigen::Index first,
                   Eigen::Ref<on_use_t<Eigen::MatrixXd, CompiledOnUse>> out) {
  for (Eigen::Index j = 0; j < w.size(); ++j) out += w(j) * f.middleRows(first + j, out.rows());
}

/// The order-th derivative along the rows of f (spacing h) at rows [begin, end), all columns.
template <class CompiledOnUse = void>
on_use_t<Eigen::MatrixXd, CompiledOnUse> derivative_rows(
    const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& f, int order, double h,
    const Differentiation& d, Eigen::Index begin, Eigen::Index end) {
  const Eigen::Index n = f.rows(), len = end - begin;
  on_use_t<Eigen::MatrixXd, CompiledOnUse> out =
      on_use_t<Eigen::MatrixXd, CompiledOnUse>::Zero(len, f.cols());
  if (len == 0) return out;
  const double scale = std::pow(h, -order);
  switch (d.method) {
    case DerivativeMethod::finite_difference: {
      const Eigen::Index half = (order + 1) / 2;
      const on_use_t<Eigen::VectorXd, CompiledOnUse> central_nodes =
          on_use_t<Eigen::VectorXd, CompiledOnUse>::LinSpaced(2 * half + 1, double(-half), double(half));
      const on_use_t<Eigen::VectorXd, CompiledOnUse> wc =
          fornberg_weights<CompiledOnUse>(central_nodes, 0.0, order).col(order) * scale;
      const Eigen::Index lo = std::max(begin, half), hi = std::min(end, n - half);
      if (hi > lo) apply_stencil<CompiledOnUse>(f, wc, lo - half, out.middleRows(lo - begin, hi - lo));
      // Edge rows: the order + 2 nodes nearest to the grid's end (2nd-order accurate).
      const Eigen::Index m = order + 2;
      for (Eigen::Index i = begin; i < end; ++i) {
        if (i >= lo && i < hi) continue;
        const Eigen::Index first = i < half ? 0 : n - m;
        const on_use_t<Eigen::VectorXd, CompiledOnUse> nodes =
            on_use_t<Eigen::VectorXd, CompiledOnUse>::LinSpaced(m, double(first - i),
                                                                double(first - i + m - 1));
        const on_use_t<Eigen::VectorXd, CompiledOnUse> w =
            fornberg_weights<CompiledOnUse>(nodes, 0.0, order).col(order) * scale;
        apply_stencil<CompiledOnUse>(f, w, first, out.middleRows(i - begin, 1));
      }
      break;
    }
    case DerivativeMethod::polynomial: {
      const on_use_t<Eigen::VectorXd, CompiledOnUse> w =
          polynomial_weights<CompiledOnUse>(d.half_width, d.degree, order) * scale;
      apply_stencil<CompiledOnUse>(f, w, begin - d.half_width, out);
      break;
    }
    case DerivativeMethod::spectral: {
      Eigen::FFT<double> fft;
      std::vector<double> in(static_cast<std::size_t>(n)), back;
      std::vector<std::complex<double>> spec;
      const double w0 = 2.0 * std::numbers::pi / (double(n) * h);
      std::vector<std::complex<double>> factor(static_cast<std::size_t>(n));
      for (Eigen::Index k = 0; k < n; ++k) {
        const Eigen::Index kk = k <= n / 2 ? k : k - n;  // signed wavenumber
        // The Nyquist mode of an even n has no sign: dropped for odd orders (its derivative is not real).
        const bool drop = n % 2 == 0 && k == n / 2 && order % 2 == 1;
        factor[std::size_t(k)] = drop ? 0.0 : std::pow(std::complex<double>(0.0, w0 * double(kk)), order);
      }
      for (Eigen::Index c = 0; c < f.cols(); ++c) {
        for (Eigen::Index i = 0; i < n; ++i) in[std::size_t(i)] = f(i, c);
        fft.fwd(spec, in);
        for (std::size_t k = 0; k < spec.size(); ++k) spec[k] *= factor[k];
        fft.inv(back, spec);
        for (Eigen::Index i = begin; i < end; ++i) out(i - begin, c) = back[std::size_t(i)];
      }
      break;
    }
  }
  return out;
}

}  // namespace detail

/// The order-th derivative (1..4) of `f` (nx x nt, e.g. `FieldData::real(c)`) along `axis`, for grid
/// spacing `step`, at the indices [begin, end) of that axis and every index of the other axis.
/// - finite differences: 2nd-order central stencils of 2 ceil(order/2) + 1 points (PDE-FIND's
///   `FiniteDiff` for orders 1, 2); rows whose stencil leaves the grid take the order + 2 nearest
///   nodes (one-sided, 2nd order), or are not allowed with `interior_only`;
/// - spectral: the DFT times (i 2 pi k / (n step))^order, for one period sampled without repeat;
///   exponentially accurate for smooth periodic data, wrong (Gibbs) otherwise;
/// - polynomial (PDE-FIND's `PolyDiff`): the degree-p least-squares polynomial over the 2w+1 points
///   centred on each point, differentiated there. On a uniform grid this is one fixed filter
///   (Savitzky-Golay weights), exact for polynomials of degree <= p; its error for smooth data is
///   O(step^(q - order)) with q the least integer > p of the parity of `order` (the window is
///   symmetric, so odd moments of an even-order filter vanish and vice versa).
/// \return (end - begin) x nt for Axis::x, nx x (end - begin) for Axis::t.
/// \throws ctrlkit::invalid_argument for an order outside 1..4, step <= 0, a range outside the
/// points the method can compute (margin), too few points for the stencil, window or FFT, a
/// polynomial degree outside [order, 2w], or non-finite data.
template <class CompiledOnUse = void>
[[nodiscard]] on_use_t<Eigen::MatrixXd, CompiledOnUse> derivative(
    const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& f, Axis axis, int order, double step,
    const Differentiation& d, Eigen::Index begin, Eigen::Index end) {
  constexpr const char* fn = "ctrlkit::identification::pde::derivative";
  const char* name = axis == Axis::x ? "x" : "t";
  const Eigen::Index n = axis == Axis::x ? f.rows() : f.cols();
  CTRLKIT_REQUIRE(order >= 1 && order <= 4, fn, "order must be in 1..4, got ", order);
  CTRLKIT_REQUIRE(step > 0.0 && std::isfinite(step), fn, "step must be positive, got ", step);
  switch (d.method) {
    case DerivativeMethod::finite_difference: {
      const Eigen::Index need = d.interior_only ? 2 * ((order + 1) / 2) + 1 : order + 2;
      CTRLKIT_REQUIRE(n >= need, fn, "too few points along ", name, " for the order-", order,
                      " finite-difference stencil: need ", need, ", got ", n);
      break;
    }
    case DerivativeMethod::spectral:
      CTRLKIT_REQUIRE(n >= 4, fn, "too few points along ", name, " for a spectral derivative: need 4, got ",
                      n);
      break;
    case DerivativeMethod::polynomial:
      CTRLKIT_REQUIRE(d.half_width >= 1, fn, "half_width must be >= 1, got ", d.half_width);
      CTRLKIT_REQUIRE(d.degree >= order && d.degree <= 2 * d.half_width, fn, "polynomial degree must be in [",
                      order, ", ", 2 * d.half_width, "] (derivative order, window - 1), got ", d.degree);
      CTRLKIT_REQUIRE(n >= 2 * d.half_width + 1, fn, "too few points along ", name,
                      " for the polynomial window: need ", 2 * d.half_width + 1, ", got ", n);
      break;
  }
  const Eigen::Index margin = d.margin(order);
  CTRLKIT_REQUIRE(begin >= margin && end <= n - margin && begin <= end, fn, "range [", begin, ", ", end,
                  ") along ", name, " outside the computable points [", margin, ", ", n - margin, ")");
  CTRLKIT_REQUIRE_FINITE(f, fn, "data");
  if (axis == Axis::x) return detail::derivative_rows<CompiledOnUse>(f, order, step, d, begin, end);
  const on_use_t<Eigen::MatrixXd, CompiledOnUse> ft = f.transpose();
  return detail::derivative_rows<CompiledOnUse>(ft, order, step, d, begin, end).transpose();
}

/// The derivative at every point the method can compute: [margin, n - margin) along `axis`.
template <class CompiledOnUse = void>
[[nodiscard]] on_use_t<Eigen::MatrixXd, CompiledOnUse> derivative(
    const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& f, Axis axis, int order, double step,
    const Differentiation& d = {}) {
  const Eigen::Index n = axis == Axis::x ? f.rows() : f.cols();
  const Eigen::Index margin = std::min(d.margin(order), n / 2);
  return derivative<CompiledOnUse>(f, axis, order, step, d, margin, n - margin);
}

/// A space axis of a 2-D field.
enum class Axis2d { x, y };

/// The order-th derivative (1..4) along `axis` of a 2-D field `f` ((nx ny) x nt, row i + nx j at
/// (x_i, y_j), e.g. `FieldData2d::field(c)`), for grid spacing `step`: the 1-D `derivative` applied to
/// every line of constant y (resp. x) and t. \return (nx ny) x nt; the lines' `margin(order)` nodes at
/// each end, which the method does not compute, are 0 (`build_linear_system_2d` never samples them).
/// \throws ctrlkit::invalid_argument if f.rows() != nx ny, and as `derivative`.
template <class CompiledOnUse = void>
[[nodiscard]] on_use_t<Eigen::MatrixXd, CompiledOnUse> derivative_2d(
    const Eigen::Ref<const on_use_t<Eigen::MatrixXd, CompiledOnUse>>& f, Eigen::Index nx, Eigen::Index ny,
    Axis2d axis, int order, double step, const Differentiation& d = {}) {
  using Matrix = on_use_t<Eigen::MatrixXd, CompiledOnUse>;
  CTRLKIT_REQUIRE(nx >= 1 && ny >= 1 && f.rows() == nx * ny, "ctrlkit::identification::pde::derivative_2d",
                  "rows: expected nx ny = ", nx * ny, " (nx ", nx, ", ny ", ny, "), got ", f.rows());
  const Eigen::Index nt = f.cols(), n = axis == Axis2d::x ? nx : ny, other = axis == Axis2d::x ? ny : nx;
  // The lines along the axis as the columns of an n x (other nt) matrix.
  Matrix lines(n, other * nt);
  for (Eigen::Index k = 0; k < nt; ++k)
    for (Eigen::Index j = 0; j < ny; ++j)
      for (Eigen::Index i = 0; i < nx; ++i) {
        if (axis == Axis2d::x)
          lines(i, j + ny * k) = f(i + nx * j, k);
        else
          lines(j, i + nx * k) = f(i + nx * j, k);
      }
  const Eigen::Index margin = std::min(d.margin(order), n / 2);
  const Matrix dl = derivative<CompiledOnUse>(lines, Axis::x, order, step, d, margin, n - margin);
  Matrix out = Matrix::Zero(f.rows(), nt);
  for (Eigen::Index k = 0; k < nt; ++k)
    for (Eigen::Index j = 0; j < ny; ++j)
      for (Eigen::Index i = 0; i < nx; ++i) {
        const Eigen::Index a = axis == Axis2d::x ? i : j;
        if (a < margin || a >= n - margin) continue;
        out(i + nx * j, k) = axis == Axis2d::x ? dl(i - margin, j + ny * k) : dl(j - margin, i + nx * k);
      }
  return out;
}

}  // namespace ctrlkit::identification::pde
