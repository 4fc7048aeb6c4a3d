// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// B, D and the initial state x0 of a state-space model by least squares on the simulation error,
/// given A and C, from data streamed in chunks.

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <Eigen/Core>
#include <Eigen/QR>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/identification/subspace/detail/linalg.hpp>

namespace ctrlkit::identification::subspace {

/// Result of `estimate_bd_x0` and `InputMatrixAccumulator::solve`.
struct InputMatrices {
  Eigen::MatrixXd B;   ///< n x m
  Eigen::MatrixXd D;   ///< p x m (zero when not estimated)
  Eigen::VectorXd x0;  ///< n (zero when not estimated)
  /// rank_deficient when the regressor lacks full column rank; not_hurwitz when A is so unstable that
  /// the regression overflows within the record (B, D, x0 are then zero)
  Status status = Status::success;
  Eigen::Index unknowns = 0;  ///< q = (n if x0) + n m + (p m if D)
  Eigen::Index rank = 0;      ///< numerical rank of the column-scaled regressor (q when full)
  /// Singular values of the column-scaled regressor (descending); the rank counts those above
  /// `rank_tolerance` times the largest.
  Eigen::VectorXd singular_values;
};

namespace detail {

/// Linear least squares `min ||Φ θ - z||` over rows that arrive in blocks, by an incremental
/// Householder QR (a TSQR with one running factor): the (q+1) x (q+1) triangular factor of `[Φ z]`
/// is updated by the QR of `[R; new rows]`, so memory is O(q (q + block)) for any number of rows and
/// the condition number is that of Φ, not its square (as with normal equations).
/// `solve` scales the columns of R to unit norm, takes its singular values (`detail::gram_spectrum`) and,
/// when one is below `rank_tolerance` times the largest, drops those directions (minimum-norm solution in the
/// kept subspace); at full rank it solves the triangular system.
class StreamedLeastSquares {
 public:
  explicit StreamedLeastSquares(Eigen::Index unknowns)
      : q_(unknowns),
        tri_(Eigen::MatrixXd::Zero(unknowns + 1, unknowns + 1)),
        colscale_(Eigen::VectorXd::Ones(unknowns + 1)) {}

  /// Adds the rows `[Φ_block z_block]` (q + 1 columns); `block` is used as workspace and overwritten.
  /// The update is the structured QR of `[R; block]` (LAPACK's `dtpqrt` idea): column j's Householder
  /// reflector has nonzeros only in row j of R and in the block's rows, so it is applied in place, in
  /// coefficient loops, without forming, copying or allocating the stacked matrix (which cost more than
  /// the arithmetic: page faults and copies took over half the time on 6-output records).
  template <class CompiledOnUse = void>
  void add(Eigen::Ref<Eigen::MatrixXd> block) {
    const Eigen::Index r = block.rows(), c = q_ + 1, ld = block.outerStride();
    if (r == 0) return;
    double* b = block.data();
    // Columns that grow without bound (an unstable A makes C A^k and the sensitivities grow like ρ^k)
    // would overflow in the squared norms: such a column is rescaled by a power of two (exact; a column
    // scaling of [Φ z] only reparametrises θ, undone in `solve`).
    for (Eigen::Index j = 0; j < c; ++j) {
      double* bj = b + j * ld;
      double big = 0.0;
      for (Eigen::Index i = 0; i < r; ++i) {
        bj[i] *= colscale_(j);
        big = std::max(big, std::abs(bj[i]));
      }
      for (Eigen::Index i = 0; i <= j; ++i) big = std::max(big, std::abs(tri_(i, j)));
      if (big > 1e100 && std::isfinite(big)) {
        const double f = std::ldexp(1.0, -std::ilogb(big));
        for (Eigen::Index i = 0; i < r; ++i) bj[i] *= f;
        for (Eigen::Index i = 0; i <= j; ++i) tri_(i, j) *= f;
        colscale_(j) *= f;
      }
    }
    // Row panels of 256 rows at a time (the same flops as one update, 2 r c², but a panel of up to
    // 256 x 31 values stays in the L2 cache while its c reflectors are applied; measured against 32, 64).
    constexpr Eigen::Index panel = 256;
    for (Eigen::Index r0 = 0; r0 < r; r0 += panel) {
      const Eigen::Index rr = std::min(panel, r - r0);
      for (Eigen::Index j = 0; j < c; ++j) {
        double* bj = b + j * ld + r0;
        Eigen::Map<Eigen::VectorXd> vj(bj,
                                       rr);  // Eigen's packet reductions (plain loops would not vectorise)
        const double sigma = vj.squaredNorm();
        if (!(sigma > 0.0)) continue;  // nothing to eliminate in this column
        // Reflector H = I - tau v vᵀ with v = [1; bj / (alpha - beta)] mapping [alpha; bj] to [beta; 0]
        // (LAPACK's dlarfg: beta = -sign(alpha) ||[alpha; bj]||, tau = (beta - alpha) / beta).
        const double alpha = tri_(j, j);
        const double norm = std::sqrt(alpha * alpha + sigma);
        const double beta = alpha > 0.0 ? -norm : norm;
        const double scale = 1.0 / (alpha - beta), tau = (beta - alpha) / beta;
        vj *= scale;
        tri_(j, j) = beta;
        for (Eigen::Index k = j + 1; k < c; ++k) {
          Eigen::Map<Eigen::VectorXd> vk(b + k * ld + r0, rr);
          const double w = tau * (tri_(j, k) + vj.dot(vk));
          tri_(j, k) -= w;
          vk -= w * vj;
        }
      }
    }
    rows_ += r;
  }

  /// Rows added so far.
  [[nodiscard]] Eigen::Index rows() const noexcept { return rows_; }

  /// Least-squares θ with the rank decision described above; `rank` and `singular_values` report it.
  template <class CompiledOnUse = void>
  [[nodiscard]] Eigen::VectorXd solve(double rank_tolerance, Eigen::Index& rank,
                                      Eigen::VectorXd& singular_values) const {
    const Eigen::MatrixXd rt = tri_.topLeftCorner(q_, q_);
    Eigen::VectorXd scale = rt.colwise().norm().transpose();
    for (Eigen::Index i = 0; i < q_; ++i) scale(i) = scale(i) > 0.0 ? 1.0 / scale(i) : 1.0;
    namespace cd = ::ctrlkit::detail;
    const Eigen::MatrixXd rs = cd::scale_columns(rt, scale);  // upper triangular
    const Eigen::VectorXd c = tri_.col(q_).head(q_);
    if (!rs.allFinite() || !c.allFinite()) {  // overflowed (an unstable A): the caller reports not_hurwitz
      singular_values = Eigen::VectorXd::Zero(q_);
      rank = 0;
      return Eigen::VectorXd::Constant(q_, std::numeric_limits<double>::quiet_NaN());
    }
    // The singular values by `gram_spectrum`: from the Gram matrix's eigenvalues when every value exceeds
    // 1e-4 σ₁ (within about ε σ₁² / σ_i ≤ 2e-12 σ₁: full rank at any tolerance below 1e-4, no vectors
    // needed), otherwise `left_svd`'s (Gram eigenvectors and Jacobi sweeps, within a few ε σ₁ of the exact
    // values, as a Jacobi SVD's).
    const cd::GramSpectrum spectrum = cd::gram_spectrum(rs);
    singular_values = spectrum.values;
    rank = cd::numerical_rank(singular_values, rank_tolerance);
    Eigen::VectorXd theta(q_);
    if (rank == q_) {
      // Full rank: the least-squares solution is R⁻¹ Qᵀz, by back substitution (backward stable; equal to
      // the SVD's V Σ⁻¹ Uᵀ Qᵀz).
      theta = c;
      for (Eigen::Index i = q_ - 1; i >= 0; --i) {
        double acc = theta(i);
        for (Eigen::Index k = i + 1; k < q_; ++k) acc -= rs(i, k) * theta(k);
        theta(i) = acc / rs(i, i);
      }
    } else {
      // Minimum norm on the kept directions: θ = V_r Σ_r⁻¹ U_rᵀ c = W_r Σ_r⁻² U_rᵀ c (W = Rᵀ U = V Σ), with
      // the leading r vectors refined to the accuracy of a Jacobi SVD first.
      cd::LeftSvd svd = spectrum.from_gram ? cd::left_svd(rs) : spectrum.full;  // a tolerance above 1e-4
      cd::refine_leading_svd(svd, rank);
      singular_values = svd.values;
      theta.setZero();
      for (Eigen::Index i = 0; i < rank; ++i) {
        const double w = svd.U.col(i).dot(c) / (singular_values(i) * singular_values(i));
        theta += w * svd.W.col(i);
      }
    }
    Eigen::VectorXd out(q_);
    for (Eigen::Index i = 0; i < q_; ++i) out(i) = colscale_(i) * (scale(i) * theta(i)) / colscale_(q_);
    return out;
  }

 private:
  Eigen::Index q_;
  Eigen::MatrixXd tri_;       // [R Qᵀz; 0 ρ], upper triangular
  Eigen::VectorXd colscale_;  // column scaling of [Φ z] inside tri_ (powers of two)
  Eigen::Index rows_ = 0;
};

/// C A^k decays geometrically for a stable A; once every entry is below this fraction of max |C| the
/// rows are set to exact zero. Their squares, and their products with the O(1) sensitivity columns
/// summed over 1e9 samples, are then below 1e-20 relative to the first row's, far under rounding;
/// propagated further they would reach the subnormal range (about 8 300 samples for |λ| = 0.92), where
/// every product costs tens to hundreds of cycles on many CPUs.
inline constexpr double decayed_output_map = 1e-30;

/// Per-sample kernel of `InputMatrixAccumulator`, in plain loops over column-major arrays: writes the p
/// regressor rows `[C A^k, C X_k, u_kᵀ ⊗ I_p, y_k]` of sample k at row `row` of `phi` (leading dimension
/// `ld`), then advances `X_{k+1} = A X_k + u_kᵀ ⊗ I_n` (into `next`, swapped) and `C A^{k+1}`.
/// `N` is the state dimension when it is known at compile time (the loops over states then unroll and
/// vectorise, without instantiating Eigen's product machinery per size) and 0 for a run-time n.
struct RegressorState {
  Eigen::Index n, m, p, nx, nd;  // states, inputs, outputs; x0 and D columns (0 when not estimated)
  const double* A;               // n x n
  const double* C;               // p x n
  double* xs;                    // n x n m, X_k
  double* next;                  // n x n m, scratch
  double* cak;                   // p x n, C A^k
  double* cak_next;              // p x n, scratch
};

template <int N>
void regressor_rows(RegressorState& st, const double* u, Eigen::Index u_stride, const double* y,
                    Eigen::Index y_stride, double* phi, Eigen::Index ld, Eigen::Index row, bool advance_cak) {
  const Eigen::Index n = N > 0 ? N : st.n, m = st.m, p = st.p, nb = n * m;
  const double* A = st.A;
  const double* C = st.C;
  double* xs = st.xs;
  double* col = phi + row;
  for (Eigen::Index j = 0; j < st.nx; ++j, col += ld)
    for (Eigen::Index i = 0; i < p; ++i) col[i] = st.cak[i + p * j];
  for (Eigen::Index j = 0; j < nb; ++j, col += ld) {  // C X_k
    const double* x = xs + n * j;
    for (Eigen::Index i = 0; i < p; ++i) {
      double acc = 0.0;
      for (Eigen::Index l = 0; l < n; ++l) acc += C[i + p * l] * x[l];
      col[i] = acc;
    }
  }
  for (Eigen::Index c = 0; c < st.nd / p; ++c)  // u_kᵀ ⊗ I_p
    for (Eigen::Index j = 0; j < p; ++j, col += ld)
      for (Eigen::Index i = 0; i < p; ++i) col[i] = i == j ? u[c * u_stride] : 0.0;
  for (Eigen::Index i = 0; i < p; ++i) col[i] = y[i * y_stride];
  for (Eigen::Index j = 0; j < nb; ++j) {  // X_{k+1} = A X_k + u_kᵀ ⊗ I_n
    const double* x = xs + n * j;
    double* out = st.next + n * j;
    for (Eigen::Index i = 0; i < n; ++i) out[i] = 0.0;
    for (Eigen::Index l = 0; l < n; ++l)
      for (Eigen::Index i = 0; i < n; ++i) out[i] += A[i + n * l] * x[l];
  }
  for (Eigen::Index c = 0; c < m; ++c)
    for (Eigen::Index j = 0; j < n; ++j) st.next[j + n * (c * n + j)] += u[c * u_stride];
  std::swap(st.xs, st.next);
  if (advance_cak) {  // C A^{k+1} = (C A^k) A
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < p; ++i) {
        double acc = 0.0;
        for (Eigen::Index l = 0; l < n; ++l) acc += st.cak[i + p * l] * A[l + n * j];
        st.cak_next[i + p * j] = acc;
      }
    std::swap(st.cak, st.cak_next);
  }
}

/// `regressor_rows<n>` for 1 <= n <= 8, `regressor_rows<0>` (run-time n) otherwise.
using RegressorKernel = void (*)(RegressorState&, const double*, Eigen::Index, const double*, Eigen::Index,
                                 double*, Eigen::Index, Eigen::Index, bool);
inline RegressorKernel regressor_kernel(Eigen::Index n) {
  switch (n) {
    case 1:
      return &regressor_rows<1>;
    case 2:
      return &regressor_rows<2>;
    case 3:
      return &regressor_rows<3>;
    case 4:
      return &regressor_rows<4>;
    case 5:
      return &regressor_rows<5>;
    case 6:
      return &regressor_rows<6>;
    case 7:
      return &regressor_rows<7>;
    case 8:
      return &regressor_rows<8>;
    default:
      return &regressor_rows<0>;
  }
}

/// Per-sample kernel of `InitialStateAccumulator`, in plain loops over column-major arrays: for up to
/// `samples` samples, writes the p rows `[C A^k, y_k - C x_k - D u_k]` at row `p i` of `rows` (leading
/// dimension `ld`; i the sample's index in the call), advances x_{k+1} = A x_k + B u_k and C A^{k+1}, and
/// stops after the sample whose C A^{k+1} has decayed below `cut` (`decayed` is then set). Returns the
/// samples written. C A^k is kept transposed, `cakt` = (C A^k)ᵀ (n x p), so that its update
/// `Aᵀ (C A^k)ᵀ` runs over the state index, whose length `N` is known at compile time for 1 <= n <= 8
/// (0: run-time n), as in `regressor_rows`.
struct InitialStateState {
  Eigen::Index n, m, p;
  const double* A;    // n x n
  const double* At;   // n x n, Aᵀ
  const double* B;    // n x m
  const double* C;    // p x n
  const double* D;    // p x m
  double* x;          // n, state of the x0 = 0 response
  double* x_next;     // n, scratch
  double* cakt;       // n x p, (C A^k)ᵀ
  double* cakt_next;  // n x p, scratch
  double cut;
};

template <int N>
Eigen::Index initial_state_rows(InitialStateState& st, const double* u, Eigen::Index u_stride,
                                const double* y, Eigen::Index y_stride, Eigen::Index samples, double* rows,
                                Eigen::Index ld, bool& decayed) {
  const Eigen::Index n = N > 0 ? N : st.n, m = st.m, p = st.p;
  // Sums go to local arrays when n is known (registers; through st's pointers the compiler must assume
  // aliasing and store every partial sum), to st's scratch otherwise.
  constexpr int L = N > 0 ? N : 1;
  double xl[L], acc[L];
  double* x = N > 0 ? xl : st.x;
  double* sum = N > 0 ? acc : st.x_next;
  if constexpr (N > 0)
    for (Eigen::Index i = 0; i < n; ++i) xl[i] = st.x[i];
  Eigen::Index k = 0;
  while (k < samples) {
    const double* uk = u + k;
    double* r = rows + k * p;
    for (Eigen::Index i = 0; i < p; ++i) {  // [C A^k (from its transpose), y_k - C x_k - D u_k]
      const double* ct = st.cakt + n * i;
      for (Eigen::Index l = 0; l < n; ++l) r[i + ld * l] = ct[l];
      double e = y[k + i * y_stride];
      for (Eigen::Index l = 0; l < n; ++l) e -= st.C[i + p * l] * x[l];
      for (Eigen::Index c = 0; c < m; ++c) e -= st.D[i + p * c] * uk[c * u_stride];
      r[i + ld * n] = e;
    }
    for (Eigen::Index i = 0; i < n; ++i) sum[i] = 0.0;  // x_{k+1} = A x_k + B u_k
    for (Eigen::Index l = 0; l < n; ++l)
      for (Eigen::Index i = 0; i < n; ++i) sum[i] += st.A[i + n * l] * x[l];
    for (Eigen::Index c = 0; c < m; ++c)
      for (Eigen::Index i = 0; i < n; ++i) sum[i] += st.B[i + n * c] * uk[c * u_stride];
    if constexpr (N > 0) {
      for (Eigen::Index i = 0; i < n; ++i) xl[i] = acc[i];
    } else {
      std::swap(st.x, st.x_next);
      x = st.x;
      sum = st.x_next;
    }
    double big = 0.0;
    for (Eigen::Index i = 0; i < p; ++i) {  // (C A^{k+1})ᵀ = Aᵀ (C A^k)ᵀ, column by column
      const double* in = st.cakt + n * i;
      double* out = N > 0 ? acc : st.cakt_next + n * i;
      for (Eigen::Index j = 0; j < n; ++j) out[j] = 0.0;
      for (Eigen::Index l = 0; l < n; ++l)
        for (Eigen::Index j = 0; j < n; ++j) out[j] += st.At[j + n * l] * in[l];
      for (Eigen::Index j = 0; j < n; ++j) big = std::max(big, std::abs(out[j]));
      if constexpr (N > 0)
        for (Eigen::Index j = 0; j < n; ++j) st.cakt_next[j + n * i] = acc[j];
    }
    std::swap(st.cakt, st.cakt_next);
    ++k;
    if (!(big > st.cut)) {  // the remaining rows are zero (see decayed_output_map)
      decayed = true;
      break;
    }
  }
  if constexpr (N > 0)
    for (Eigen::Index i = 0; i < n; ++i) st.x[i] = xl[i];
  return k;
}

/// `initial_state_rows<n>` for 1 <= n <= 8, `initial_state_rows<0>` (run-time n) otherwise (a template, so
/// that a program instantiates the nine kernels only if it uses `InitialStateAccumulator`).
using InitialStateKernel = Eigen::Index (*)(InitialStateState&, const double*, Eigen::Index, const double*,
                                            Eigen::Index, Eigen::Index, double*, Eigen::Index, bool&);
template <class CompiledOnUse = void>
InitialStateKernel initial_state_kernel(Eigen::Index n) {
  switch (n) {
    case 1:
      return &initial_state_rows<1>;
    case 2:
      return &initial_state_rows<2>;
    case 3:
      return &initial_state_rows<3>;
    case 4:
      return &initial_state_rows<4>;
    case 5:
      return &initial_state_rows<5>;
    case 6:
      return &initial_state_rows<6>;
    case 7:
      return &initial_state_rows<7>;
    case 8:
      return &initial_state_rows<8>;
    default:
      return &initial_state_rows<0>;
  }
}

}  // namespace detail

/// Streaming least squares for `θ = [x0; vec B; vec D]` given A and C: the model output
/// `ŷ_k = C A^k x0 + Σ_{i<k} C A^{k-1-i} B u_i + D u_k` is linear in θ, and the regressor rows φ_k are
/// reduced block by block by an incremental Householder QR (`detail::StreamedLeastSquares`; memory
/// independent of N, no normal equations). `solve` scales the columns, decides the rank from the singular
/// values of the scaled triangular factor and reports it (`InputMatrices::rank`, `singular_values`).
/// Chunks must arrive in time order; their sizes are free.
class InputMatrixAccumulator {
 public:
  /// \param A n x n, \param C p x n, \param inputs m (>= 1).
  /// \param estimate_d false forces D = 0, \param estimate_x0 false forces x0 = 0.
  /// \throws ctrlkit::invalid_argument on inconsistent sizes or NaN/Inf in A, C.
  InputMatrixAccumulator(Eigen::Ref<const Eigen::MatrixXd> A, Eigen::Ref<const Eigen::MatrixXd> C,
                         Eigen::Index inputs, bool estimate_d = true, bool estimate_x0 = true)
      : a_(A), c_(C), m_(inputs), nx_(estimate_x0 ? A.rows() : 0), nd_(estimate_d ? C.rows() * inputs : 0) {
    constexpr const char* fn = "ctrlkit::identification::subspace::InputMatrixAccumulator";
    const Eigen::Index n = A.rows();
    CTRLKIT_REQUIRE_SIZE(A, n, n, fn, "A");
    CTRLKIT_REQUIRE(C.cols() == n, fn, "C: expected ", n, " columns, got ", C.cols());
    CTRLKIT_REQUIRE(inputs >= 1, fn, "inputs: expected >= 1, got ", inputs);
    CTRLKIT_REQUIRE_FINITE(A, fn, "A");
    CTRLKIT_REQUIRE_FINITE(C, fn, "C");
    cak_ = C;
    cak_cut_ = detail::decayed_output_map * C.cwiseAbs().maxCoeff();
    xs_ = Eigen::MatrixXd::Zero(n, n * m_);
  }

  /// Adds the next chunk of the record.
  /// \param u rows x m inputs, \param y rows x p outputs (samples as rows).
  /// \throws ctrlkit::invalid_argument on inconsistent sizes or NaN/Inf.
  template <class CompiledOnUse = void>
  void push(Eigen::Ref<const Eigen::MatrixXd> u, Eigen::Ref<const Eigen::MatrixXd> y) {
    constexpr const char* fn = "ctrlkit::identification::subspace::InputMatrixAccumulator::push";
    CTRLKIT_REQUIRE(u.cols() == m_, fn, "u: expected ", m_, " columns, got ", u.cols());
    CTRLKIT_REQUIRE_SIZE(y, u.rows(), c_.rows(), fn, "y");
    CTRLKIT_REQUIRE_FINITE(u, fn, "u");
    CTRLKIT_REQUIRE_FINITE(y, fn, "y");
    accumulate(u, y);
    samples_ += u.rows();
  }

  /// Samples pushed so far.
  [[nodiscard]] Eigen::Index samples() const noexcept { return samples_; }

  /// The least-squares B, D, x0 of the samples pushed so far.
  /// \param rank_tolerance singular values of the column-scaled regressor below `rank_tolerance` times the
  /// largest are treated as zero (minimum-norm solution; `status` is then `rank_deficient`).
  /// \throws ctrlkit::invalid_argument if fewer output values than unknowns were pushed.
  template <class CompiledOnUse = void>
  [[nodiscard]] InputMatrices solve(double rank_tolerance = 1e-10) const {
    const Eigen::Index n = a_.rows(), p = c_.rows(), q = unknowns(), nb = n * m_;
    CTRLKIT_REQUIRE(samples_ * p >= q, "ctrlkit::identification::subspace::InputMatrixAccumulator::solve",
                    "expected at least ", q, " output values for ", q, " unknowns, got ", samples_ * p);
    InputMatrices out;
    Eigen::VectorXd theta = ls_.solve(rank_tolerance, out.rank, out.singular_values);
    out.unknowns = q;
    out.status = out.rank < q ? Status::rank_deficient : Status::success;
    if (!theta.allFinite()) {
      // An unstable A whose powers overflow within the record: the simulation-error regression is not
      // defined in floating point. B, D, x0 = 0 (the zero model's error, ||y||) and the status says why.
      theta.setZero();
      out.rank = 0;
      out.status = Status::not_hurwitz;
    }
    out.x0 = nx_ > 0 ? Eigen::VectorXd(theta.head(n)) : Eigen::VectorXd::Zero(n);
    out.B = Eigen::Map<const Eigen::MatrixXd>(theta.data() + nx_, n, m_);
    out.D = nd_ > 0 ? Eigen::MatrixXd(Eigen::Map<const Eigen::MatrixXd>(theta.data() + nx_ + nb, p, m_))
                    : Eigen::MatrixXd::Zero(p, m_);
    return out;
  }

 private:
  // Rows `[C A^k, C X_k, u_kᵀ ⊗ I_p, y_k]` of the regressor (X_k = ∂x_k/∂vec B), gathered in blocks of
  // `chunk` samples and reduced into the running QR factor (kernel: `detail::regressor_rows`).
  template <class CompiledOnUse = void>
  void accumulate(Eigen::Ref<const Eigen::MatrixXd> u, Eigen::Ref<const Eigen::MatrixXd> y) {
    const Eigen::Index n = a_.rows(), p = c_.rows(), N = u.rows(), q = unknowns();
    constexpr Eigen::Index chunk = 512;
    Eigen::MatrixXd phi(chunk * p, q + 1);  // [φ_k y_k] rows
    xs_next_.resize(n, n * m_);
    cak_next_.resize(p, n);
    detail::RegressorState st{
        n, m_, p, nx_, nd_, a_.data(), c_.data(), xs_.data(), xs_next_.data(), cak_.data(), cak_next_.data()};
    const detail::RegressorKernel kernel = detail::regressor_kernel(n);
    Eigen::Index fill = 0;
    for (Eigen::Index k = 0; k < N; ++k) {
      const bool advance = nx_ > 0 && !cak_zero_;
      kernel(st, u.data() + k, u.outerStride(), y.data() + k, y.outerStride(), phi.data(), phi.rows(),
             fill * p, advance);
      if (advance) {
        const Eigen::Map<const Eigen::MatrixXd> cak(st.cak, p, n);
        if (!(cak.cwiseAbs().maxCoeff() > cak_cut_)) {  // decayed (see detail::decayed_output_map)
          Eigen::Map<Eigen::MatrixXd>(st.cak, p, n).setZero();
          cak_zero_ = true;
        }
      }
      if (++fill == chunk || k + 1 == N) {
        ls_.add(phi.topRows(fill * p));
        fill = 0;
      }
    }
    // The kernel swaps the buffers it writes into: keep the current X_k and C A^k in xs_ and cak_.
    if (st.xs != xs_.data()) xs_.swap(xs_next_);
    if (st.cak != cak_.data()) cak_.swap(cak_next_);
  }

  [[nodiscard]] Eigen::Index unknowns() const noexcept { return nx_ + a_.rows() * m_ + nd_; }

  Eigen::MatrixXd a_, c_;
  Eigen::Index m_, nx_, nd_;
  detail::StreamedLeastSquares ls_{unknowns()};
  Eigen::MatrixXd cak_;  // C A^k at the next sample
  double cak_cut_ = 0.0;
  bool cak_zero_ = false;               // C A^k has decayed to (set) zero
  Eigen::MatrixXd xs_;                  // ∂x_k/∂vec B at the next sample
  Eigen::MatrixXd xs_next_, cak_next_;  // scratch of the kernel
  Eigen::Index samples_ = 0;
};

/// Streaming least squares for the initial state alone, given A, B, C, D: x0 minimises
/// `Σ_k ||y_k - C A^k x0 - ŷ_k||²` (ŷ: the model's response from x0 = 0), with rows `[C A^k, y_k - ŷ_k]`
/// reduced by the incremental QR of `detail::StreamedLeastSquares` (n unknowns) and its rank decision.
/// For a stable A the rows vanish once C A^k has decayed (`detail::decayed_output_map`); from then on
/// `push` only counts samples, so the cost is that of the record's prefix (a few hundred samples for
/// |λ| <= 0.9), not of N. Chunks in time order, any sizes.
class InitialStateAccumulator {
 public:
  /// \param A n x n, \param B n x m, \param C p x n, \param D p x m.
  /// \throws ctrlkit::invalid_argument on inconsistent sizes or NaN/Inf.
  InitialStateAccumulator(Eigen::Ref<const Eigen::MatrixXd> A, Eigen::Ref<const Eigen::MatrixXd> B,
                          Eigen::Ref<const Eigen::MatrixXd> C, Eigen::Ref<const Eigen::MatrixXd> D)
      : a_(A), b_(B), c_(C), d_(D), ls_(A.rows()) {
    constexpr const char* fn = "ctrlkit::identification::subspace::InitialStateAccumulator";
    const Eigen::Index n = A.rows();
    CTRLKIT_REQUIRE_SIZE(A, n, n, fn, "A");
    CTRLKIT_REQUIRE(B.rows() == n, fn, "B: expected ", n, " rows, got ", B.rows());
    CTRLKIT_REQUIRE(C.cols() == n, fn, "C: expected ", n, " columns, got ", C.cols());
    CTRLKIT_REQUIRE_SIZE(D, C.rows(), B.cols(), fn, "D");
    CTRLKIT_REQUIRE_FINITE(A, fn, "A");
    CTRLKIT_REQUIRE_FINITE(B, fn, "B");
    CTRLKIT_REQUIRE_FINITE(C, fn, "C");
    CTRLKIT_REQUIRE_FINITE(D, fn, "D");
    x_ = Eigen::VectorXd::Zero(n);
    at_ = A.transpose();
    cakt_ = C.transpose();
    cut_ = detail::decayed_output_map * C.cwiseAbs().maxCoeff();
  }

  /// Adds the next chunk. \param u rows x m, \param y rows x p (samples as rows).
  /// \throws ctrlkit::invalid_argument on inconsistent sizes or NaN/Inf.
  template <class CompiledOnUse = void>
  void push(Eigen::Ref<const Eigen::MatrixXd> u, Eigen::Ref<const Eigen::MatrixXd> y) {
    constexpr const char* fn = "ctrlkit::identification::subspace::InitialStateAccumulator::push";
    CTRLKIT_REQUIRE(u.cols() == b_.cols(), fn, "u: expected ", b_.cols(), " columns, got ", u.cols());
    CTRLKIT_REQUIRE_SIZE(y, u.rows(), c_.rows(), fn, "y");
    CTRLKIT_REQUIRE_FINITE(u, fn, "u");
    CTRLKIT_REQUIRE_FINITE(y, fn, "y");
    const Eigen::Index n = a_.rows(), p = c_.rows();
    // Blocks of about 256 rows (the panel of `StreamedLeastSquares::add`): small enough for the heap's
    // free lists and the L1/L2 caches (a 512-sample block, 170 kB on 6 outputs, was mapped fresh and
    // page-faulted on every call).
    const Eigen::Index chunk = std::max<Eigen::Index>(1, 256 / p);
    Eigen::MatrixXd rows(std::min(chunk, std::max<Eigen::Index>(u.rows(), 1)) * p, n + 1);
    Eigen::VectorXd next(n);
    Eigen::MatrixXd cakt_next(n, p);
    detail::InitialStateState st{n,         b_.cols(), p,         a_.data(),   at_.data(),   b_.data(),
                                 c_.data(), d_.data(), x_.data(), next.data(), cakt_.data(), cakt_next.data(),
                                 cut_};
    const detail::InitialStateKernel kernel = detail::initial_state_kernel<CompiledOnUse>(n);
    for (Eigen::Index k = 0; k < u.rows() && !decayed_;) {
      const Eigen::Index take = std::min(rows.rows() / p, u.rows() - k);
      const Eigen::Index done = kernel(st, u.data() + k, u.outerStride(), y.data() + k, y.outerStride(), take,
                                       rows.data(), rows.rows(), decayed_);
      ls_.add(rows.topRows(done * p));
      k += done;
    }
    // The kernel swaps the buffers it writes into: keep the current x_k and (C A^k)ᵀ in x_ and cakt_.
    if (st.x != x_.data()) x_.swap(next);
    if (st.cakt != cakt_.data()) cakt_.swap(cakt_next);
    samples_ += u.rows();
  }

  /// Samples pushed so far.
  [[nodiscard]] Eigen::Index samples() const noexcept { return samples_; }

  /// True once C A^k has decayed: further samples do not change x0.
  [[nodiscard]] bool decayed() const noexcept { return decayed_; }

  /// The least-squares x0 (minimum norm on the kept directions), with the rank decision of
  /// `detail::StreamedLeastSquares::solve`; `rank` and `singular_values` report it.
  template <class CompiledOnUse = void>
  [[nodiscard]] Eigen::VectorXd solve(double rank_tolerance, Eigen::Index& rank,
                                      Eigen::VectorXd& singular_values) const {
    Eigen::VectorXd x0 = ls_.solve(rank_tolerance, rank, singular_values);
    if (!x0.allFinite()) {  // powers of an unstable A overflowed within the record
      x0.setZero();
      rank = 0;
    }
    return x0;
  }

 private:
  Eigen::MatrixXd a_, b_, c_, d_;
  detail::StreamedLeastSquares ls_;
  Eigen::VectorXd x_;     // state of the x0 = 0 response at the next sample
  Eigen::MatrixXd at_;    // Aᵀ
  Eigen::MatrixXd cakt_;  // (C A^k)ᵀ at the next sample
  double cut_ = 0.0;
  bool decayed_ = false;
  Eigen::Index samples_ = 0;
};

/// B, D and x0 by linear least squares on the simulation error, given A and C, in one pass over the
/// record (see `InputMatrixAccumulator`, which also serves records that do not fit in memory).
/// \param A n x n, \param C p x n, \param u N x m, \param y N x p (samples as rows).
/// \param estimate_d false forces D = 0, \param estimate_x0 false forces x0 = 0.
/// \param rank_tolerance relative pivot threshold of the solve.
/// \throws ctrlkit::invalid_argument on inconsistent sizes, non-finite data or too few samples.
template <class CompiledOnUse = void>
[[nodiscard]] InputMatrices estimate_bd_x0(Eigen::Ref<const Eigen::MatrixXd> A,
                                           Eigen::Ref<const Eigen::MatrixXd> C,
                                           Eigen::Ref<const Eigen::MatrixXd> u,
                                           Eigen::Ref<const Eigen::MatrixXd> y, bool estimate_d = true,
                                           bool estimate_x0 = true, double rank_tolerance = 1e-10) {
  constexpr const char* fn = "ctrlkit::identification::subspace::estimate_bd_x0";
  CTRLKIT_REQUIRE_SIZE(C, y.cols(), A.rows(), fn, "C");
  CTRLKIT_REQUIRE(y.rows() == u.rows(), fn, "y: expected ", u.rows(), " samples, got ", y.rows());
  InputMatrixAccumulator acc(A, C, u.cols(), estimate_d, estimate_x0);
  acc.push(u, y);
  return acc.solve(rank_tolerance);
}

}  // namespace ctrlkit::identification::subspace
