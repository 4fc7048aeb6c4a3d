// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Vector relative degree at a point, with a status when it is not defined there, and the
/// normal-form coordinates `T(x) = (h_i, L_f h_i, ..., L_f^{r_i-1} h_i)_i`. The decoupling matrix
/// `A(x)` and `b(x)` come from `ctrlkit::ad::decoupling` (the hot path) for the r found here.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include <Eigen/Core>
#include <Eigen/SVD>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/autodiff/lie_derivative.hpp>
#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/core/types.hpp>

namespace ctrlkit::control {

/// The vector relative degree of a model at a point, or why it is not defined there.
template <int P>
struct RelativeDegreeResult {
  /// `success`; `undefined_relative_degree` when some `L_g L_f^k h_i` vanishes at x without vanishing
  /// near x, or no order up to MaxOrder is nonzero; `singular_decoupling` when every r_i exists but
  /// `A(x)` does not have full row rank.
  Status status = Status::success;
  /// r_i per output; -1 for an output whose relative degree is not defined at x.
  Eigen::Matrix<int, P, 1> degrees;
  int total = 0;               ///< sum of the defined r_i
  int output = -1;             ///< diagnostics: the first offending output i (or -1)
  int order = -1;              ///< diagnostics: the offending k of `L_g L_f^k h_i` (or -1)
  double gradient_norm = 0.0;  ///< diagnostics: |grad L_g L_f^k h_i(x)| at the offending (i, k)
  /// `sigma_min / sigma_max` of A(x) (p <= m singular values; 0 if p > m or undefined).
  double decoupling_conditioning = 0.0;
  std::string message;  ///< a sentence saying what was found; empty on success
};

namespace detail {
template <class M>
inline constexpr int default_max_order = M::state_dim == Eigen::Dynamic ? 6 : M::state_dim;
}  // namespace detail

/// Vector relative degree of `x' = f + g u, y = h` at x: `r_i` is the least k + 1 with a row
/// `(L_{g_j} L_f^k h_i(x))_j` of max-norm above `tol`. Well-definedness needs every lower
/// `L_{g_j} L_f^k h_i` to vanish on a neighbourhood of x; this is tested to first order (value and
/// gradient both at most `tol`; a function vanishing to second order at x, like x1^2, is not caught),
/// and the decoupling matrix must have full row rank (`sigma_min > tol * sigma_max`).
/// \tparam MaxOrder largest relative degree searched; 0 (the default) means `state_dim`, or 6 for
///   models of dynamic size.
/// \param model a `ctrlkit::ad::LieSystem`.
/// \param x the point (size `state_dim`), finite.
/// \param tol absolute tolerance on the Lie derivatives (their units are those of y over time^k;
///   scale the model so that O(1) entries are meaningful).
/// \throws ctrlkit::invalid_argument if `tol <= 0`, x has the wrong size, or x is not finite.
template <int MaxOrder = 0, ad::LieSystem M>
[[nodiscard]] RelativeDegreeResult<M::output_dim> relative_degree(const M& model,
                                                                  const Vector<double, M::state_dim>& x,
                                                                  double tol = 1e-10) {
  static_assert(MaxOrder >= 0, "ctrlkit::control::relative_degree: MaxOrder must be non-negative");
  constexpr int max_order = MaxOrder == 0 ? detail::default_max_order<M> : MaxOrder;
  constexpr const char* func = "ctrlkit::control::relative_degree";
  CTRLKIT_REQUIRE(tol > 0, func, "tol = ", tol, " must be positive");
  constexpr int K = max_order - 1;
  const auto mixed = ad::input_lie_derivatives<K>(model, x);
  const int p = ctrlkit::detail::output_size(model);
  const int n = static_cast<int>(x.size());
  const int m = ctrlkit::detail::input_size(model);

  RelativeDegreeResult<M::output_dim> out;
  out.degrees = Eigen::Matrix<int, M::output_dim, 1>::Constant(p, -1);
  for (int i = 0; i < p; ++i)
    for (int k = 0; k <= K; ++k)
      if (mixed.along[static_cast<std::size_t>(k)].row(i).cwiseAbs().maxCoeff() > tol) {
        out.degrees(i) = k + 1;
        break;
      }

  // First-order test that the vanishing L_g L_f^k h_i vanish near x too: their gradients, one
  // coordinate direction per sweep (S = Dual<double, 1>).
  Eigen::MatrixXd grad2 = Eigen::MatrixXd::Zero(p, K + 1);  // squared gradient norms
  for (int l = 0; l < n; ++l) {
    Vector<ad::Dual<double, 1>, M::state_dim> xl = x.template cast<ad::Dual<double, 1>>();
    xl(l).derivative(0) = 1.0;
    const auto dl = ad::input_lie_derivatives<K>(model, xl);
    for (int k = 0; k <= K; ++k)
      for (int i = 0; i < p; ++i)
        for (int j = 0; j < m; ++j) {
          const double d = dl.along[static_cast<std::size_t>(k)](i, j).derivative(0);
          grad2(i, k) += d * d;
        }
  }
  for (int i = 0; i < p && out.output < 0; ++i) {
    const int last = out.degrees(i) < 0 ? K + 1 : out.degrees(i) - 1;  // orders that must vanish
    for (int k = 0; k < last; ++k) {
      const double g = std::sqrt(grad2(i, k));
      if (g > tol) {
        out.status = Status::undefined_relative_degree;
        out.output = i;
        out.order = k;
        out.gradient_norm = g;
        out.message =
            ctrlkit::detail::concat("output ", i, ": L_g L_f^", k, " h vanishes at x but its gradient (norm ",
                                    g, ") does not, so it is nonzero arbitrarily near x");
        break;
      }
    }
  }
  for (int i = 0; i < p; ++i) {
    if (out.degrees(i) < 0) {
      if (out.status == Status::success) {
        out.status = Status::undefined_relative_degree;
        out.output = i;
        out.message = ctrlkit::detail::concat(
            "output ", i, ": L_g L_f^k h vanishes at x for every k < MaxOrder = ", max_order);
      }
      out.degrees(i) = -1;
    } else {
      out.total += out.degrees(i);
    }
  }
  // A result contradicted by the gradient test is not a relative degree: report it as undefined.
  if (out.status == Status::undefined_relative_degree && out.output >= 0 && out.order >= 0)
    out.degrees(out.output) = -1, out.total = 0;
  if (out.status != Status::success) return out;

  Eigen::MatrixXd A(p, m);
  for (int i = 0; i < p; ++i) A.row(i) = mixed.along[static_cast<std::size_t>(out.degrees(i) - 1)].row(i);
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues();
  if (p <= m && sv(0) > 0) out.decoupling_conditioning = sv(p - 1) / sv(0);
  if (p > m || !(out.decoupling_conditioning > tol)) {
    out.status = Status::singular_decoupling;
    out.message = ctrlkit::detail::concat(
        "every output has a relative degree, but the decoupling matrix A(x) (", p, "x", m,
        ") does not have full row rank: sigma_min/sigma_max = ", out.decoupling_conditioning);
  }
  return out;
}

/// Normal-form coordinates from a decoupling sweep:
/// `T = (h_1, ..., L_f^{r_1-1} h_1, h_2, ..., L_f^{r_p-1} h_p)`, of size `sum r_i`.
template <class S, int P, int Mi, int K>
[[nodiscard]] Vector<S, Eigen::Dynamic> normal_form(const ad::Decoupling<S, P, Mi, K>& d) {
  Vector<S, Eigen::Dynamic> T(d.r.sum());
  Eigen::Index row = 0;
  for (Eigen::Index i = 0; i < d.r.size(); ++i)
    for (int k = 0; k < d.r(i); ++k) T(row++) = d.lie(i, k);
  return T;
}

/// Normal-form coordinates `T(x)` for relative degrees r (1 <= r_i <= K): the `L_f^k h_i(x)`,
/// k < r_i, stacked output by output.
/// \throws ctrlkit::invalid_argument on a size mismatch, non-finite x, or r_i outside [1, K].
template <int K, ad::LieSystem M, class S>
[[nodiscard]] Vector<S, Eigen::Dynamic> normal_form(const M& model, const Vector<S, M::state_dim>& x,
                                                    const Eigen::Matrix<int, M::output_dim, 1>& r) {
  constexpr const char* func = "ctrlkit::control::normal_form";
  const int p = ctrlkit::detail::output_size(model);
  CTRLKIT_REQUIRE(r.size() == p, func, "r: expected ", p, " entries, got ", r.size());
  for (int i = 0; i < p; ++i)
    CTRLKIT_REQUIRE(r(i) >= 1 && r(i) <= K, func, "r(", i, ") = ", r(i), " is outside [1, K = ", K, "]");
  const auto L = ad::lie_derivatives<K - 1>(model, x);
  Vector<S, Eigen::Dynamic> T(r.sum());
  Eigen::Index row = 0;
  for (int i = 0; i < p; ++i)
    for (int k = 0; k < r(i); ++k) T(row++) = L(i, k);
  return T;
}

}  // namespace ctrlkit::control
