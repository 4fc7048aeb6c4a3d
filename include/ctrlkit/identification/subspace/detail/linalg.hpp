// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Small dense helpers of the subspace module: rank-aware least squares, symmetric square roots and the
// filter Riccati equation, beside the realization tools' order choice, SVD and Krylov bases.

#include <algorithm>
#include <cmath>
#include <limits>

#include <cstdint>
#include <numeric>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/lti/detail/linalg.hpp>

namespace ctrlkit::detail {

// The order choice and the SVD are those of the realization tools (lti/detail/linalg.hpp): one SVD
// type for both modules, compiled once in a program that uses both.
using lti::detail::apply_householder_q;
using lti::detail::cholesky;
using lti::detail::cholesky_solve;
using lti::detail::choose_order;
using lti::detail::krylov_basis;
using lti::detail::lu_solve;
using lti::detail::multiply;
using lti::detail::multiply_transposed;
using lti::detail::scale_columns;
using lti::detail::scale_rows;
using lti::detail::Svd;
using lti::detail::svd;
using lti::detail::svd_full_u;
using lti::detail::svd_full_v;
using lti::detail::svd_u;
using lti::detail::svd_v;
using lti::detail::svd_values;
using lti::detail::transposed;

/// Number of singular values above `rtol` times the largest (and above zero).
template <class CompiledOnUse = void>
Eigen::Index numerical_rank(const Eigen::VectorXd& sv, double rtol) {
  Eigen::Index rank = 0;
  const double cut = sv.size() > 0 ? rtol * sv(0) : 0.0;
  while (rank < sv.size() && sv(rank) > cut && sv(rank) > 0.0) ++rank;
  return rank;
}

/// `left_svd`'s result: `Svd` (U r x r, values descending, V empty) and W = Aᵀ U (c x r, column i = σ_i v_i),
/// which `refine_leading_svd` needs.
struct LeftSvd : Svd {
  Eigen::MatrixXd W;  ///< Aᵀ U, columns in the order of `values`
};

namespace left_svd_detail {

/// One-sided Jacobi sweeps on the columns of W (c x r, squared norms `sq`), the rotations applied to U too:
/// every pair (i, j), i < `lead`, i < j, with `|w_iᵀ w_j| > tol ||w_i|| ||w_j||` is rotated to orthogonality,
/// except pairs whose columns are both at the rounding level `floor_sq` (squared norm); at most 30 sweeps.
template <class Matrix>
void sweeps(Matrix& w, Matrix& u, Eigen::VectorXd& sq, Eigen::Index lead, double tol, double floor_sq) {
  const Eigen::Index r = w.cols();
  for (int sweep = 0; sweep < 30; ++sweep) {
    bool rotated = false;
    for (Eigen::Index i = 0; i < std::min(lead, r - 1); ++i)
      for (Eigen::Index j = i + 1; j < r; ++j) {
        const double al = sq(i), be = sq(j);
        if (al <= floor_sq && be <= floor_sq) continue;
        const double ga = w.col(i).dot(w.col(j));
        if (!(std::abs(ga) > tol * std::sqrt(al * be))) continue;
        rotated = true;
        // The rotation that makes columns i and j orthogonal (Hestenes; t = tan θ, the smaller root).
        const double zeta = (be - al) / (2.0 * ga);
        const double t = (zeta >= 0.0 ? 1.0 : -1.0) / (std::abs(zeta) + std::sqrt(1.0 + zeta * zeta));
        const double cs = 1.0 / std::sqrt(1.0 + t * t), sn = cs * t;
        for (Matrix* m : {&w, &u})
          for (Eigen::Index k = 0; k < m->rows(); ++k) {
            const double x = (*m)(k, i), y = (*m)(k, j);
            (*m)(k, i) = cs * x - sn * y;
            (*m)(k, j) = sn * x + cs * y;
          }
        sq(i) = w.col(i).squaredNorm();
        sq(j) = w.col(j).squaredNorm();
      }
    if (!rotated) break;
  }
}

/// Writes U, W and the values into `out` in descending order of `sq`.
template <class Matrix>
void sorted(const Matrix& w, const Matrix& u, const Eigen::VectorXd& sq, LeftSvd& out) {
  const Eigen::Index r = w.cols();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(r));
  std::iota(order.begin(), order.end(), Eigen::Index(0));
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index x, Eigen::Index y) { return sq(x) > sq(y); });
  out.values.resize(r);
  out.U.resize(u.rows(), r);
  out.W.resize(w.rows(), r);
  for (Eigen::Index i = 0; i < r; ++i) {
    const Eigen::Index k = order[std::size_t(i)];
    out.values(i) = std::sqrt(sq(k));
    out.U.col(i) = u.col(k);
    out.W.col(i) = w.col(k);
  }
}

inline constexpr double value_tolerance = 1e-8;  ///< pair non-orthogonality left by `left_svd`
inline constexpr double vector_tolerance = 4.0 * std::numeric_limits<double>::epsilon();  ///< by `refine`

}  // namespace left_svd_detail

/// Left singular vectors U (r x r) and singular values (descending) of an r x c matrix A with r <= c, the
/// SVD that the subspace step needs (it never uses V); a tall A goes to `svd(a, svd_u)` (W empty).
///
/// Steps: (1) the symmetric eigenproblem of the Gram matrix `A Aᵀ` (Householder tridiagonalisation and
/// implicit QR, `Eigen::SelfAdjointEigenSolver`, about 10x cheaper than the two-sided Jacobi SVD of `svd`)
/// gives an orthogonal U₀; (2) `W = Aᵀ U₀` has nearly orthogonal columns whose norms are the singular
/// values; (3) one-sided (Hestenes) Jacobi sweeps rotate every pair of columns of W whose relative
/// non-orthogonality `|w_iᵀ w_j| / (||w_i|| ||w_j||)` exceeds 1e-8, the rotations accumulated into U.
///
/// Accuracy. Step (1) alone resolves only what the squared values can: the eigenvalues of `A Aᵀ` carry an
/// absolute error of about ε σ₁², so singular values below about sqrt(ε) σ₁ ≈ 1e-8 σ₁ lose their relative
/// accuracy and the vectors of such a cluster mix. Step (2) takes the values from A itself: a column's
/// norm is off only by the squares of its relative non-orthogonalities to the others, which step (3)
/// brings below 1e-8, so every singular value has a relative error below about r · 1e-16 plus the
/// rounding of W (a few ε σ₁ absolute, as any SVD of A); columns both at that rounding level (norm below
/// `sqrt(c) ε σ₁`) are left as they are. The vectors are those of the Gram matrix, exact to about
/// ε σ₁² / (σ_i² - σ_j²) between directions i and j; `refine_leading_svd` makes the leading ones as
/// accurate as a Jacobi SVD's (ε σ₁ / gap) once the order is known. On noisy data step (3) rotates
/// nothing (the Gram vectors are already orthogonal to ~ε σ₁² / (σ_i σ_j)); near-exact data with values
/// below 1e-8 σ₁ makes it sweep their cluster.
template <class CompiledOnUse = void>
LeftSvd left_svd(const Eigen::MatrixXd& a) {
  using Matrix = on_use_t<Eigen::MatrixXd, CompiledOnUse>;
  const Eigen::Index r = a.rows(), c = a.cols();
  LeftSvd out;
  if (r > c || r == 0) {
    static_cast<Svd&>(out) = svd(a, svd_u);
    return out;
  }
  Matrix gram = Matrix::Zero(r, r);
  gram.template selfadjointView<Eigen::Lower>().rankUpdate(a);
  const Eigen::SelfAdjointEigenSolver<Matrix> eig(gram, Eigen::ComputeEigenvectors);
  if (eig.info() != Eigen::Success) {  // the QR iteration did not converge (not seen in practice)
    static_cast<Svd&>(out) = svd(a, svd_u);
    out.W = multiply(transposed(a), out.U);
    return out;
  }
  Matrix u = eig.eigenvectors().rowwise().reverse();  // descending eigenvalues first
  Matrix w = multiply(transposed(a), u);              // c x r, columns σ_i v_i up to rounding
  Eigen::VectorXd sq(r);
  for (Eigen::Index i = 0; i < r; ++i) sq(i) = w.col(i).squaredNorm();
  const double floor =
      std::sqrt(double(c)) * std::numeric_limits<double>::epsilon() * std::sqrt(sq.maxCoeff());
  left_svd_detail::sweeps(w, u, sq, r, left_svd_detail::value_tolerance, floor * floor);
  left_svd_detail::sorted(w, u, sq, out);
  return out;
}

/// Makes the leading `n` left singular vectors of `left_svd` as accurate as a Jacobi SVD's: every pair
/// (i, j) with i < n is rotated until `|w_iᵀ w_j| <= 4 ε ||w_i|| ||w_j||` (pairs that both lie beyond n do
/// not change the leading subspace and are left alone); values and order are updated.
template <class CompiledOnUse = void>
void refine_leading_svd(LeftSvd& d, Eigen::Index n) {
  using Matrix = on_use_t<Eigen::MatrixXd, CompiledOnUse>;
  const Eigen::Index r = d.U.cols();
  if (d.W.cols() != r || n <= 0 || r == 0) return;  // from the tall path: already a Jacobi SVD
  Matrix w = d.W, u = d.U;
  Eigen::VectorXd sq = d.values.cwiseAbs2();
  const double floor = std::sqrt(double(w.rows())) * std::numeric_limits<double>::epsilon() * d.values(0);
  left_svd_detail::sweeps(w, u, sq, n, left_svd_detail::vector_tolerance, floor * floor);
  left_svd_detail::sorted(w, u, sq, d);
}

/// Eigenvalues (ascending) of a symmetric tridiagonal matrix (diagonal d, off-diagonal e) by implicit QL
/// iteration in its root-free form (Pal, Walker and Kahan; Parlett, "The Symmetric Eigenvalue Problem",
/// §8.15): the sweep works on the squares e_i² and the squared cosines and sines, so that a rotation costs
/// two divisions instead of a square root and two divisions, and the chase, which is one chain of dependent
/// operations, runs about 1.5x as fast as the QR of `Eigen::SelfAdjointEigenSolver`. Shifts are Wilkinson's
/// from the leading 2 x 2 block (one square root per sweep); an off-diagonal is negligible when
/// `e_i² <= ε² (|d_i| + |d_{i+1}|)²`, the test of Eigen's solver. The same backward stability as the QR:
/// absolute errors of a few ε ||T||. Returns false after 30 sweeps per eigenvalue without convergence.
template <class CompiledOnUse = void>
bool tridiagonal_eigenvalues(Eigen::VectorXd d, const Eigen::VectorXd& e, Eigen::VectorXd& out) {
  const Eigen::Index r = d.size();
  constexpr double eps = std::numeric_limits<double>::epsilon();
  Eigen::VectorXd e2 = Eigen::VectorXd::Zero(r);  // squared off-diagonal, e2(r - 1) = 0
  for (Eigen::Index i = 0; i + 1 < r; ++i) e2(i) = e(i) * e(i);
  const auto negligible = [&](Eigen::Index i) {
    const double scale = std::abs(d(i)) + std::abs(d(i + 1));
    return e2(i) <= eps * eps * scale * scale || e2(i) < std::numeric_limits<double>::min();
  };
  for (Eigen::Index l = 0; l < r; ++l) {
    for (int sweep = 0;; ++sweep) {
      Eigen::Index m = l;
      while (m + 1 < r && !negligible(m)) ++m;
      if (m == l) break;  // d(l) is an eigenvalue
      if (sweep == 30) return false;
      // Wilkinson's shift: the eigenvalue of the leading 2 x 2 block nearer d(l).
      const double el = std::sqrt(e2(l)), g = (d(l + 1) - d(l)) / (2.0 * el);
      const double sigma = d(l) - el / (g + std::copysign(std::hypot(g, 1.0), g));
      // One QL sweep from m up to l on the squares: p = (c γ)² / c² tracks the rotated pivot.
      double c = 1.0, s = 0.0, gamma = d(m) - sigma, p = gamma * gamma;
      for (Eigen::Index i = m - 1; i >= l; --i) {
        const double bb = e2(i), sum = p + bb;
        if (i != m - 1) e2(i + 1) = s * sum;
        // 1/p is formed beside 1/sum, off the chain of dependent operations: γ²/c = γ² sum / p.
        const double old_c = c, old_gamma = gamma, alpha = d(i), inv_sum = 1.0 / sum, inv_p = 1.0 / p;
        c = p * inv_sum;
        s = bb * inv_sum;
        gamma = c * (alpha - sigma) - s * old_gamma;
        d(i + 1) = old_gamma + (alpha - gamma);
        p = c != 0.0 ? gamma * gamma * sum * inv_p : old_c * bb;
      }
      e2(l) = s * p;
      d(l) = sigma + gamma;
    }
  }
  std::sort(d.data(), d.data() + r);
  out = std::move(d);
  return true;
}

namespace leading_svd_detail {

/// LU with partial pivoting of `T - λ I` for a symmetric tridiagonal T (diagonal d, off-diagonal e): rows
/// i and i + 1 are exchanged when the subdiagonal entry is the larger, so U has two superdiagonals. A zero
/// pivot is replaced by `tiny` (inverse iteration needs only the direction of the solution).
struct ShiftedTridiagonalLu {
  Eigen::VectorXd u0, u1, u2, mult;  ///< U's diagonal and superdiagonals, L's multipliers
  std::vector<char> swapped;         ///< rows i, i + 1 exchanged at step i

  ShiftedTridiagonalLu(const Eigen::VectorXd& d, const Eigen::VectorXd& e, double lambda, double tiny) {
    const Eigen::Index r = d.size();
    u0.resize(r);
    u1 = u2 = mult = Eigen::VectorXd::Zero(r);
    swapped.assign(std::size_t(r), 0);
    double piv = d(0) - lambda, sup = r > 1 ? e(0) : 0.0;  // the working row: (piv, sup) at (i, i + 1)
    for (Eigen::Index i = 0; i + 1 < r; ++i) {
      const double sub = e(i), next = d(i + 1) - lambda, next_sup = i + 2 < r ? e(i + 1) : 0.0;
      if (std::abs(piv) >= std::abs(sub)) {
        if (piv == 0.0) piv = tiny;
        u0(i) = piv;
        u1(i) = sup;
        mult(i) = sub / piv;
        piv = next - mult(i) * sup;
        sup = next_sup;
      } else {
        swapped[std::size_t(i)] = 1;
        u0(i) = sub;
        u1(i) = next;
        u2(i) = next_sup;
        mult(i) = piv / sub;
        piv = sup - mult(i) * next;
        sup = -mult(i) * next_sup;
      }
    }
    u0(r - 1) = piv == 0.0 ? tiny : piv;
  }

  /// x := (T - λ I)⁻¹ x.
  void solve(Eigen::VectorXd& x) const {
    const Eigen::Index r = u0.size();
    for (Eigen::Index i = 0; i + 1 < r; ++i) {
      if (swapped[std::size_t(i)]) std::swap(x(i), x(i + 1));
      x(i + 1) -= mult(i) * x(i);
    }
    for (Eigen::Index i = r - 1; i >= 0; --i) {
      double v = x(i);
      if (i + 1 < r) v -= u1(i) * x(i + 1);
      if (i + 2 < r) v -= u2(i) * x(i + 2);
      x(i) = v / u0(i);
    }
  }
};

inline constexpr double gram_floor = 1e-8;  ///< smallest λ_min / λ_max for values from the Gram eigenvalues
inline constexpr int max_refinements = 8;   ///< Rayleigh–Ritz steps before falling back to `left_svd`

}  // namespace leading_svd_detail

/// `gram_spectrum`'s result: all singular values of A, and what `leading_left_svd` reuses.
struct GramSpectrum {
  Eigen::VectorXd values;         ///< all r singular values, descending
  Eigen::MatrixXd packed;         ///< Householder tridiagonalisation Qᵀ A Aᵀ Q = T (Eigen's packed form)
  Eigen::VectorXd coeffs;         ///< the reflectors' coefficients
  Eigen::VectorXd diagonal, off;  ///< T's diagonal and off-diagonal
  Eigen::VectorXd eigenvalues;    ///< T's eigenvalues, ascending
  LeftSvd full;                   ///< `left_svd(a)`, when the values come from it (`from_gram` false)
  bool from_gram = false;         ///< values are the square roots of T's eigenvalues
};

/// The singular values of an r x c matrix A (r <= c), the first half of the subspace step's SVD, whose
/// second half (`leading_left_svd`) forms only the leading n left vectors once the order n is chosen.
///
/// The Gram matrix `A Aᵀ` is reduced to tridiagonal form T (`Eigen::Tridiagonalization`) and T's
/// eigenvalues are computed without vectors (root-free QL, `tridiagonal_eigenvalues`). They carry an absolute
/// error of about ε σ₁², so a value σ_i taken as their square root is within about ε σ₁² / σ_i of the exact
/// one: that is done when every eigenvalue exceeds 1e-8 λ_max (every σ_i above 1e-4 σ₁, as on noisy data),
/// which bounds the error by about 1e4 ε σ₁ ≈ 2e-12 σ₁. Otherwise (values near sqrt(ε) σ₁, as on exact or
/// nearly exact data, or a tall A) the values are `left_svd`'s, within a few ε σ₁.
template <class CompiledOnUse = void>
GramSpectrum gram_spectrum(const Eigen::MatrixXd& a) {
  using Matrix = on_use_t<Eigen::MatrixXd, CompiledOnUse>;
  const Eigen::Index r = a.rows(), c = a.cols();
  GramSpectrum out;
  const auto full = [&] {
    out.full = left_svd(a);
    out.values = out.full.values;
    out.from_gram = false;
    return out;
  };
  if (r > c || r < 2) return full();
  Matrix gram = Matrix::Zero(r, r);
  gram.template selfadjointView<Eigen::Lower>().rankUpdate(a);
  const Eigen::Tridiagonalization<Matrix> tri(gram);
  out.diagonal = tri.diagonal();
  out.off = tri.subDiagonal();
  Eigen::VectorXd lambda;
  if (!tridiagonal_eigenvalues(out.diagonal, out.off, lambda)) return full();  // not seen in practice
  if (!(lambda(r - 1) > 0.0) || !(lambda(0) >= leading_svd_detail::gram_floor * lambda(r - 1))) return full();
  out.eigenvalues = lambda;
  out.values = lambda.reverse().cwiseSqrt();
  out.packed = tri.packedMatrix();
  out.coeffs = tri.householderCoefficients();
  out.from_gram = true;
  return out;
}

/// The leading n left singular vectors of A (U, r x n) and its singular values (all r, the leading n
/// recomputed from A itself), from `gram_spectrum(a)`; V is left empty.
///
/// Steps: (1) inverse iteration on T for its n largest eigenvalues (three solves each, every iterate
/// orthogonalised against the vectors before it, so that close eigenvalues get orthogonal vectors), mapped
/// back by the reflectors of the tridiagonalisation; (2) Rayleigh–Ritz on A: with W = Aᵀ U = V Σ Yᵀ (a Jacobi
/// SVD of the c x n matrix W), U Y, V and Σ satisfy Aᵀ (U Y) = V Σ exactly, and the residual
/// R = A V - U Y Σ bounds the error of the leading subspace by `||R|| / (σ_n - σ_{n+1})` (Wedin); while a
/// column of R exceeds `8 sqrt(c) ε σ₁` (a few times the rounding of R itself) U is replaced by an
/// orthonormal basis of A V (one step of subspace iteration, which shrinks the error by (σ_{n+1}/σ_n)²).
/// So the leading subspace is accurate to about `8 sqrt(c) ε σ₁ / gap`, as a Jacobi SVD's, and the leading
/// values within a few ε σ₁. After 8 steps without that residual (a gap at the rounding level), and on
/// `gram_spectrum`'s full path, the result is `left_svd`'s with `refine_leading_svd`.
template <class CompiledOnUse = void>
Svd leading_left_svd(const Eigen::MatrixXd& a, const GramSpectrum& g, Eigen::Index n) {
  using Matrix = on_use_t<Eigen::MatrixXd, CompiledOnUse>;
  const Eigen::Index r = a.rows(), c = a.cols();
  n = std::clamp<Eigen::Index>(n, 0, r);
  const auto from_full = [&](LeftSvd d) {
    refine_leading_svd(d, n);
    Svd out;
    out.U = d.U.leftCols(n);
    out.values = d.values;
    return out;
  };
  if (!g.from_gram) return from_full(g.full);
  // (1) Inverse iteration on T, from a fixed pseudo-random start.
  const double lambda_max = g.eigenvalues(r - 1);
  const double tiny = std::numeric_limits<double>::epsilon() * lambda_max;
  Matrix z(r, n);
  std::uint64_t seed = 0x9E3779B97F4A7C15ULL;
  for (Eigen::Index i = 0; i < n; ++i) {
    const leading_svd_detail::ShiftedTridiagonalLu lu(g.diagonal, g.off, g.eigenvalues(r - 1 - i), tiny);
    Eigen::VectorXd x(r);
    for (Eigen::Index k = 0; k < r; ++k) {
      seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
      x(k) = double(seed >> 11) * 0x1.0p-53 * 2.0 - 1.0;
    }
    for (int it = 0; it < 3; ++it) {
      lu.solve(x);
      for (int pass = 0; pass < 2; ++pass)
        for (Eigen::Index j = 0; j < i; ++j) {
          double dot = 0.0;
          for (Eigen::Index k = 0; k < r; ++k) dot += z(k, j) * x(k);
          for (Eigen::Index k = 0; k < r; ++k) x(k) -= dot * z(k, j);
        }
      double norm = 0.0;
      for (Eigen::Index k = 0; k < r; ++k) norm += x(k) * x(k);
      norm = std::sqrt(norm);
      for (Eigen::Index k = 0; k < r; ++k) x(k) /= norm;
    }
    for (Eigen::Index k = 0; k < r; ++k) z(k, i) = x(k);
  }
  // U = Q z, Q = H_0 H_1 ... H_{r-2}; H_k acts on rows k+1.. with the vector [1; packed(k+2.., k)].
  // Coefficient loops: Eigen's block products here would be more instantiations for a few thousand flops.
  // The last reflector acts on row r-1 alone (an empty essential part).
  for (Eigen::Index j = 0; j < n; ++j) z(r - 1, j) *= 1.0 - g.coeffs(r - 2);
  for (Eigen::Index k = r - 3; k >= 0; --k) {
    const double* v = g.packed.data() + g.packed.rows() * k + k + 2;  // the essential part, rows k+2..
    const Eigen::Index len = r - k - 2;
    for (Eigen::Index j = 0; j < n; ++j) {
      double* col = z.data() + r * j + k + 1;
      double dot = col[0];
      for (Eigen::Index l = 0; l < len; ++l) dot += v[l] * col[l + 1];
      dot *= g.coeffs(k);
      col[0] -= dot;
      for (Eigen::Index l = 0; l < len; ++l) col[l + 1] -= dot * v[l];
    }
  }
  // (2) Rayleigh–Ritz with a residual test.
  const double tol = 8.0 * std::sqrt(double(c)) * std::numeric_limits<double>::epsilon() * g.values(0);
  Eigen::MatrixXd u = z;
  for (int step = 0; step <= leading_svd_detail::max_refinements; ++step) {
    const Svd f = svd(transposed(multiply(transposed(u), a)), svd_u | svd_v);  // Aᵀ U = V Σ Yᵀ
    u = multiply(u, f.V);
    const Eigen::MatrixXd av = multiply(a, f.U);
    const Eigen::MatrixXd res = av - scale_columns(u, f.values);
    double worst = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) {
      double sq = 0.0;
      for (Eigen::Index k = 0; k < r; ++k) sq += res(k, j) * res(k, j);
      worst = std::max(worst, std::sqrt(sq));
    }
    if (worst <= tol) {
      Svd out;
      out.U = std::move(u);
      out.values = g.values;
      out.values.head(n) = f.values;
      return out;
    }
    u = svd(av, svd_u).U;
  }
  return from_full(left_svd(a));
}

/// Minimum-norm least-squares solution X of `A X = B`, treating singular values of A below `rtol` times
/// the largest as zero (`detail::svd`).
template <class CompiledOnUse = void>
Eigen::MatrixXd lstsq(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double rtol) {
  const Svd d = svd(a, svd_u | svd_v);
  const Eigen::Index rank = numerical_rank(d.values, rtol);
  const Eigen::VectorXd inv = d.values.head(rank).cwiseInverse();
  return multiply(d.V.leftCols(rank), scale_rows(multiply(transposed(d.U.leftCols(rank)), b), inv));
}

/// Pseudo-inverse `V_r Σ_r⁻¹ U_rᵀ` of A with the rank rule of `lstsq`; cheaper than `lstsq(A, I)`, which
/// would multiply by the identity (n (ps)² flops, 7 % of the B/D stage on 6 outputs with s = 15).
template <class CompiledOnUse = void>
Eigen::MatrixXd pseudo_inverse(const Eigen::MatrixXd& a, double rtol) {
  const Svd d = svd(a, svd_u | svd_v);
  const Eigen::Index rank = numerical_rank(d.values, rtol);
  const Eigen::VectorXd inv = d.values.head(rank).cwiseInverse();
  return multiply(d.V.leftCols(rank), scale_rows(transposed(d.U.leftCols(rank)), inv));
}

/// X with `X T = B` for a square lower-triangular T: by substitution when T is known to be nonsingular
/// (`nonsingular`, e.g. a Cholesky factor whose pivots passed a threshold), otherwise the minimum-norm
/// least-squares X of `Tᵀ Xᵀ = Bᵀ` with the rank threshold `rtol` (`lstsq`).
template <class CompiledOnUse = void>
Eigen::MatrixXd right_divide_lower(const Eigen::MatrixXd& b, const Eigen::MatrixXd& t, bool nonsingular,
                                   double rtol) {
  if (!nonsingular) return transposed(lstsq(transposed(t), transposed(b), rtol));
  Eigen::MatrixXd x = b;
  t.triangularView<Eigen::Lower>().solveInPlace<Eigen::OnTheRight>(x);
  return x;
}

/// `(S + Sᵀ)/2` of a square S.
template <class CompiledOnUse = void>
Eigen::MatrixXd symmetric_part(const Eigen::MatrixXd& s) {
  Eigen::MatrixXd out(s.rows(), s.cols());
  for (Eigen::Index j = 0; j < s.cols(); ++j)
    for (Eigen::Index i = 0; i < s.rows(); ++i) out(i, j) = 0.5 * (s(i, j) + s(j, i));
  return out;
}

/// Symmetric part `(S + Sᵀ)/2` decomposed as `V diag(σ) Vᵀ = |S|` (the SVD of a symmetric matrix; for a
/// positive semidefinite S, |S| = S and this is its eigendecomposition).
template <class CompiledOnUse = void>
Svd symmetric_abs(const Eigen::MatrixXd& s) {
  return svd(symmetric_part(s), svd_u | svd_v);
}

/// The positive semidefinite part `(S + |S|)/2` of a symmetric S (negative eigenvalues set to zero).
template <class CompiledOnUse = void>
Eigen::MatrixXd psd_part(const Eigen::MatrixXd& s) {
  const Svd d = symmetric_abs(s);
  const Eigen::MatrixXd sym = symmetric_part(s);
  const Eigen::MatrixXd out = 0.5 * (sym + multiply_transposed(scale_columns(d.V, d.values), d.V));
  return symmetric_part(out);
}

/// Result of the filter Riccati equation.
struct FilterRiccati {
  Eigen::MatrixXd P;    ///< stabilising solution
  Eigen::MatrixXd K;    ///< Kalman gain (A P C' + S)(C P C' + R)^{-1}
  Eigen::MatrixXd Re;   ///< innovation covariance C P C' + R
  double residual = 0;  ///< max-abs residual of the Riccati equation relative to max(1, |P|)
  bool converged = false;
};

/// Stabilising solution of `P = A P Aᵀ + Q - (A P Cᵀ + S)(C P Cᵀ + R)^{-1}(A P Cᵀ + S)ᵀ` by the
/// structured doubling algorithm, after removing the cross term S. R must be positive definite.
template <class CompiledOnUse = void>
FilterRiccati solve_filter_riccati(const Eigen::MatrixXd& a, const Eigen::MatrixXd& c,
                                   const Eigen::MatrixXd& q, const Eigen::MatrixXd& s,
                                   const Eigen::MatrixXd& r) {
  const Eigen::Index n = a.rows();
  FilterRiccati out;
  Eigen::MatrixXd rl;
  if (!cholesky(r, rl)) {  // R not positive definite: the caller's precondition; no solution
    out.P = out.K = out.Re = Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN());
    out.residual = std::numeric_limits<double>::infinity();
    return out;
  }
  const Eigen::MatrixXd sri = transposed(cholesky_solve(rl, transposed(s)));  // S R^{-1}
  const Eigen::MatrixXd abar = a - multiply(sri, c);
  // Q̄ kept positive semidefinite (estimated covariances can be slightly indefinite).
  const Eigen::MatrixXd qbar = psd_part(q - multiply_transposed(sri, s));
  Eigen::MatrixXd ak = transposed(abar);
  Eigen::MatrixXd gk = multiply(transposed(c), cholesky_solve(rl, c));
  Eigen::MatrixXd hk = qbar;
  const Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd rhs(n, 2 * n);
  for (int it = 0; it < 100; ++it) {
    // W = I + G_k H_k is nonsingular (G_k, H_k are positive semidefinite, so the eigenvalues of G_k H_k
    // are real and >= 0): one LU with partial pivoting solves for both right-hand sides.
    const Eigen::MatrixXd wk = eye + multiply(gk, hk);
    rhs.leftCols(n) = ak;
    rhs.rightCols(n) = gk;
    const Eigen::MatrixXd sol = lu_solve(wk, rhs);
    const Eigen::MatrixXd wa = sol.leftCols(n);   // W^{-1} A_k
    const Eigen::MatrixXd wg = sol.rightCols(n);  // W^{-1} G_k
    Eigen::MatrixXd hn = hk + multiply(transposed(ak), multiply(hk, wa));
    gk = gk + multiply_transposed(multiply(ak, wg), ak);
    ak = multiply(ak, wa);
    hn = symmetric_part(hn);
    gk = symmetric_part(gk);
    const double change = (hn - hk).cwiseAbs().maxCoeff();
    hk = hn;
    if (!hk.allFinite()) break;
    if (change <= 1e-14 * std::max(1.0, hk.cwiseAbs().maxCoeff())) {
      out.converged = true;
      break;
    }
  }
  out.P = hk;
  const Eigen::MatrixXd hct = multiply_transposed(hk, c);  // P Cᵀ
  out.Re = multiply(c, hct) + r;
  const Eigen::MatrixXd apc = multiply(a, hct) + s;
  Eigen::MatrixXd rel;
  if (!cholesky(out.Re, rel)) {
    out.K = Eigen::MatrixXd::Constant(n, c.rows(), std::numeric_limits<double>::quiet_NaN());
    out.residual = std::numeric_limits<double>::infinity();
    out.converged = false;
    return out;
  }
  out.K = transposed(cholesky_solve(rel, transposed(apc)));
  const Eigen::MatrixXd res =
      multiply_transposed(multiply(a, hk), a) + q - multiply_transposed(out.K, apc) - hk;
  out.residual = res.cwiseAbs().maxCoeff() / std::max(1.0, hk.cwiseAbs().maxCoeff());
  out.converged = out.converged && hk.allFinite();
  return out;
}

}  // namespace ctrlkit::detail
