// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// The convergence certificate of Theorems 1 and 2 of the biped paper ((145)-(176), proof in
/// Appendix B): for a feedback-linearising tracking controller with gains α^i and scale ε, the
/// scaled tracking error enters a ball of computable radius at a computable exponential rate.
/// The printed formulas contain typos; every quantity below is re-derived from Appendix B, and
/// docs/analysis.md records the derivation and each departure from the printed text.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <ctrlkit/analysis/lyapunov.hpp>
#include <ctrlkit/analysis/stability.hpp>
#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/core/status.hpp>

namespace ctrlkit::analysis {

/// Bounds on the internal (zero) dynamics T_n for Theorem 1, (134) and (148)-(150). Leave
/// CertificateDesign::zero_dynamics empty for a fully feedback-linearisable system (Theorem 2).
struct ZeroDynamicsBounds {
  double delta_n1 = 0.0;  ///< Δ_n1 > 0: Δ_n1 ‖T_n‖² <= L_n, (148)
  double delta_n2 = 0.0;  ///< Δ_n2 >= Δ_n1: L_n <= Δ_n2 ‖T_n‖², (148)
  double delta_n3 = 0.0;  ///< Δ_n3 > 0: ‖∇L_n‖ <= Δ_n3 ‖T_n‖, (150)
  /// γ_n > 0: decay rate of L_n along the undisturbed zero dynamics, dL_n/dt <= -γ_n L_n; (149)
  /// and (156) print it as "31 α_x" (a garbled glyph).
  double decay_rate = 0.0;
  double lipschitz = 0.0;  ///< M_n >= 0: ‖β(T_n, ē) - β(T_n, 0)‖ <= M_n ‖ē‖, (134)
  double phi_norm = 0.0;   ///< ‖φ_Tn‖ >= 0, bound of the disturbance gain (164) of the zero dynamics
};

/// What the certificate needs to know about a design, for m outputs with relative degrees r_i.
struct CertificateDesign {
  /// α^i = (α^i_1, ..., α^i_{r_i}) per output: the gains of (87)/(154), A_L^i = companion_matrix(α^i).
  std::vector<Eigen::VectorXd> gains;
  /// Φ^i per output, r_i x p, unscaled: row j (1-based) is (∂L_f^{j-1} h_i / ∂x) [q_1 ... q_p],
  /// so that φ^i(ε) = diag(ε, ε², ..., ε^{r_i}) Φ^i is the disturbance gain of (127)/(163). When
  /// Φ^i depends on x, pass entrywise bounds of |Φ^i| over the operating region: ‖φ‖₂ is monotone
  /// in the entries of a non-negative matrix, so the certificate stays valid. Empty vector: no
  /// disturbance gains at all (every Φ^i = 0).
  std::vector<Eigen::MatrixXd> disturbance_gains;
  double disturbance_bound = 0.0;                   ///< w̄ = sup_t ‖Ω_un(t) + Ω_n(t)‖ >= 0, (161)
  std::optional<ZeroDynamicsBounds> zero_dynamics;  ///< Theorem 1 when set, Theorem 2 when empty
  /// c > 0, the weight of each Young split ab <= a²/(4c) + c b² that bounds a disturbance term; the
  /// paper takes c = 1/46, whence its constants 529/46 = 1/(4c) and (m+1)/46 = (m+1) c.
  double young_weight = 1.0 / 46.0;
};

/// Which reading of the printed formulas of Theorem 2 (and the P22 of Theorem 1) a certificate
/// follows. The printed formulas disagree with each other and with their proof (docs/analysis.md,
/// "Readings of Theorem 2"); each reading returns every quantity, so a user can reproduce the
/// paper's numbers and see where they come from. In every reading the labels of (116)-(117) are
/// read the right way round (λ*_max the largest eigenvalue: the paper's own P = 9.922 needs
/// 1/(ε · 1.0005)), and rate, radius and ultimate bound follow (174), (176) and (A127) from the
/// reading's P, S1, S2, Q_min, Q_max.
enum class CertificateReading {
  /// ctrlkit's derivation (the default): d_i = (1/(4c)) k ‖φ^i‖² ‖E_L^i‖² / (½ ε² λ_min(E_L^i)),
  /// S1 = m c w̄² (Theorem 2), the computed eigenvalues.
  corrected,
  /// (168)-(176) exactly as printed, with the paper's stated eigenvalue (StatedValues::lambda_min,
  /// the paper's 0.005) in place of every λ_min(E_L^i) and λ*_min: d_i = (1/(4c)) k ‖φ^i‖²
  /// ‖E_L^i‖² / ((1/(2ε²)) λ_min), S1 = (m + 1) c w̄² (171).
  printed_paper_eigenvalue,
  /// (168)-(176) exactly as printed, with the computed eigenvalues (λ*_min = 5.0025e-4 for the
  /// paper's gains).
  printed_corrected_eigenvalue,
  /// As printed_paper_eigenvalue, with the disturbance term of (A93) instead of (168): the
  /// denominator 1/(2 ε² λ_min), i.e. d_i = (1/(4c)) k ‖φ^i‖² ‖E_L^i‖² 2 ε² λ_min.
  appendix_paper_eigenvalue,
  /// As printed_corrected_eigenvalue with the (A93) denominator.
  appendix_corrected_eigenvalue,
  /// The corrected reading with P replaced by the paper's stated P (StatedValues::P, 9.922): what
  /// the paper's P would certify with the correct S1, S2 and Q_max. Theorem 2 only.
  corrected_paper_P,
};

/// Every reading, in declaration order.
inline constexpr std::array<CertificateReading, 6> certificate_readings{
    CertificateReading::corrected,
    CertificateReading::printed_paper_eigenvalue,
    CertificateReading::printed_corrected_eigenvalue,
    CertificateReading::appendix_paper_eigenvalue,
    CertificateReading::appendix_corrected_eigenvalue,
    CertificateReading::corrected_paper_P};

/// Name of a reading, e.g. `"printed_paper_eigenvalue"` (the enumerator's name).
[[nodiscard]] constexpr std::string_view to_string(CertificateReading r) noexcept {
  switch (r) {
    case CertificateReading::corrected:
      return "corrected";
    case CertificateReading::printed_paper_eigenvalue:
      return "printed_paper_eigenvalue";
    case CertificateReading::printed_corrected_eigenvalue:
      return "printed_corrected_eigenvalue";
    case CertificateReading::appendix_paper_eigenvalue:
      return "appendix_paper_eigenvalue";
    case CertificateReading::appendix_corrected_eigenvalue:
      return "appendix_corrected_eigenvalue";
    case CertificateReading::corrected_paper_P:
      return "corrected_paper_P";
  }
  return "unknown";
}

/// Values the paper states instead of deriving them; used only by the readings named after them.
struct StatedValues {
  /// The small eigenvalue of E_L the paper uses ((116) prints 0.005 for it; the computed one is
  /// 5.0025e-4). Used by printed_paper_eigenvalue and appendix_paper_eigenvalue; > 0.
  double lambda_min = 0.005;
  double P = 9.922;  ///< The paper's P (Section 4, ε = 0.1); used by corrected_paper_P.
};

/// Every quantity of Theorems 1-2 at one (ε, k), named as in the paper.
///
/// Theorem 2 (no zero dynamics), derived in docs/analysis.md from Appendix B:
/// - E_L^i solves (A_L^i)ᵀ E + E A_L^i = -I, (113); λ*_max = max_i λ_max(E_L^i), λ*_min = min_i
///   λ_min(E_L^i), (116)-(117) with the labels the right way round.
/// - P = 1/(ε λ*_max) - Σ_i d_i, d_i = (1/(4c)) k ‖φ^i‖² ‖E_L^i‖² / (½ ε² λ_min(E_L^i)): (168) and
///   (A93) with the denominator read as ½ ε² λ_min (the paper prints 1/(2ε²) λ_min and
///   1/(2 ε² λ_min)). Then dL/dt <= -P L + S1-rate, L = k Σ ½ ēᵢᵀ E_L^i ēᵢ, (A94).
/// - α_s = P/2 (A95), S = 2 α_s (A96), S1 = m c w̄² (A97), S2 = Q_min = (k/2) λ*_min (A98),
///   Q_max = (k/2) λ*_max (175); rate of L: S S2 / Q_max (174), (A119); rate of the output error:
///   S S2 / (2 Q_max) (A121); radius r = sqrt(S1 / (S S2)) (176), the ball where dL/dt < 0 (A123);
///   ultimate bound of ‖ē‖: r sqrt(Q_max / Q_min) (A127).
/// Theorem 1 adds the zero dynamics: P becomes the 2x2 matrix [[P11, P12], [P12, P22]] of
/// (155)-(158) with P22 the P above, α_s = λ_min(P)/2 (159), S1 = (m + 1) c w̄², S2 = Q_min =
/// min{Δ_n1, (k/2) λ*_min} (162), Q_max = max{Δ_n2, (k/2) λ*_max} (166).
/// There, radius and bounds refer to the whole transformed state ‖(T_n, ē)‖.
/// The theorem's condition: P ≻ 0 (168) and S S2 > 1.
/// When S <= 0 no decay is certified: rate, output_rate are 0 and radius, ultimate_bound +inf.
/// These are the formulas of CertificateReading::corrected; the other readings change d_i, S1,
/// the small eigenvalue or P as documented there, and the fields hold what that reading uses.
struct ConvergenceCertificate {
  double eps = 0.0;  ///< ε
  double k = 0.0;    ///< k(ε)
  int theorem = 2;   ///< 1 (with zero dynamics) or 2 (fully linearisable)
  CertificateReading reading = CertificateReading::corrected;  ///< the reading the fields follow
  /// `Status::success`; `Status::not_hurwitz` when some A_L^i is not Hurwitz, or the status of the
  /// Lyapunov solve of (113) (`singular`, `no_convergence`) when it failed: then only eps, k, theorem,
  /// lambda fields of the outputs checked so far are meaningful, `radius` = `ultimate_bound` = +inf and
  /// condition_holds is false. `Status::ill_conditioned` when a quantity came out NaN (ε or k so extreme
  /// that inf − inf occurs): P, α_s, S, S S2, rate, output_rate = 0, radius, ultimate_bound = +inf,
  /// condition_holds false.
  Status status = Status::success;
  std::vector<Eigen::MatrixXd> E_L;  ///< E_L^i, r_i x r_i, (113)
  std::vector<double> lambda_max;    ///< λ_max(E_L^i) = ‖E_L^i‖₂
  /// λ_min(E_L^i); the stated eigenvalue in the *_paper_eigenvalue readings
  std::vector<double> lambda_min;
  double lambda_max_star = 0.0;             ///< λ*_max = max_i λ_max(E_L^i), (116)
  double lambda_min_star = 0.0;             ///< λ*_min = min_i λ_min(E_L^i), (117)
  std::vector<double> phi_norm;             ///< ‖φ^i(ε)‖₂, (163)
  std::vector<double> disturbance_penalty;  ///< d_i, the subtracted terms of (158)
  double P = 0.0;                           ///< P of (168) (Theorem 2), = P22 of (158) (Theorem 1)
  double P11 = 0.0;                         ///< (156), Theorem 1 only
  double P12 = 0.0;                         ///< (157), Theorem 1 only
  double alpha_s = 0.0;          ///< α_s(ε): P/2 (A95) or λ_min([[P11, P12], [P12, P22]])/2 (159)
  double S = 0.0;                ///< 2 α_s, (160)/(A96)
  double S1 = 0.0;               ///< m c w̄² (Theorem 2) or (m + 1) c w̄² (Theorem 1), (161)/(A97)
  double S2 = 0.0;               ///< (k/2) λ*_min (172)/(A98), or min{Δ_n1, (k/2) λ*_min} (162)
  double Q_min = 0.0;            ///< lower Lyapunov constant, L >= Q_min ‖ē‖², (A117); equals S2
  double Q_max = 0.0;            ///< upper Lyapunov constant, L <= Q_max ‖ē‖², (175)/(166)
  double S_times_S2 = 0.0;       ///< S S2
  double rate = 0.0;             ///< S S2 / Q_max: exponential rate of L, (174)/(A119)
  double output_rate = 0.0;      ///< S S2 / (2 Q_max): rate of the output error, (A121)
  double radius = 0.0;           ///< sqrt(S1 / (S S2)), (176): dL/dt < 0 outside this ball
  double ultimate_bound = 0.0;   ///< radius sqrt(Q_max / Q_min): ultimate bound of ‖ē‖, (A127)
  bool P_positive = false;       ///< P > 0 (Theorem 2) or P ≻ 0 (Theorem 1)
  bool condition_holds = false;  ///< P_positive and S S2 > 1: the theorem's hypothesis
};

}  // namespace ctrlkit::analysis

namespace ctrlkit::detail {

template <class CompiledOnUse = void>
void check_certificate_design(const analysis::CertificateDesign& d, const char* func) {
  const std::size_t m = d.gains.size();
  CTRLKIT_REQUIRE(m >= 1, func, "gains: expected at least one output, got 0");
  CTRLKIT_REQUIRE(d.disturbance_gains.empty() || d.disturbance_gains.size() == m, func,
                  "disturbance_gains: expected 0 or ", m, " matrices, got ", d.disturbance_gains.size());
  for (std::size_t i = 0; i < m; ++i) {
    CTRLKIT_REQUIRE(d.gains[i].size() >= 1, func, "gains[", i, "]: expected at least one gain");
    CTRLKIT_REQUIRE_FINITE(d.gains[i], func, "gains[", i, "]");
    if (!d.disturbance_gains.empty()) {
      const Eigen::MatrixXd& F = d.disturbance_gains[i];
      CTRLKIT_REQUIRE(F.rows() == d.gains[i].size(), func, "disturbance_gains[", i, "]: expected ",
                      d.gains[i].size(), " rows (the relative degree), got ", F.rows());
      CTRLKIT_REQUIRE(F.cols() == d.disturbance_gains[0].cols(), func, "disturbance_gains[", i,
                      "]: expected ", d.disturbance_gains[0].cols(), " columns (p), got ", F.cols());
      CTRLKIT_REQUIRE_FINITE(F, func, "disturbance_gains[", i, "]");
    }
  }
  CTRLKIT_REQUIRE(std::isfinite(d.disturbance_bound) && d.disturbance_bound >= 0.0, func,
                  "disturbance_bound: expected finite and >= 0, got ", d.disturbance_bound);
  CTRLKIT_REQUIRE(std::isfinite(d.young_weight) && d.young_weight > 0.0, func,
                  "young_weight: expected finite and > 0, got ", d.young_weight);
  if (d.zero_dynamics) {
    const analysis::ZeroDynamicsBounds& z = *d.zero_dynamics;
    CTRLKIT_REQUIRE(std::isfinite(z.delta_n1) && z.delta_n1 > 0.0, func,
                    "zero_dynamics.delta_n1: expected > 0, got ", z.delta_n1);
    CTRLKIT_REQUIRE(std::isfinite(z.delta_n2) && z.delta_n2 >= z.delta_n1, func,
                    "zero_dynamics.delta_n2: expected >= delta_n1, got ", z.delta_n2);
    CTRLKIT_REQUIRE(std::isfinite(z.delta_n3) && z.delta_n3 > 0.0, func,
                    "zero_dynamics.delta_n3: expected > 0, got ", z.delta_n3);
    CTRLKIT_REQUIRE(std::isfinite(z.decay_rate) && z.decay_rate > 0.0, func,
                    "zero_dynamics.decay_rate: expected > 0, got ", z.decay_rate);
    CTRLKIT_REQUIRE(std::isfinite(z.lipschitz) && z.lipschitz >= 0.0, func,
                    "zero_dynamics.lipschitz: expected >= 0, got ", z.lipschitz);
    CTRLKIT_REQUIRE(std::isfinite(z.phi_norm) && z.phi_norm >= 0.0, func,
                    "zero_dynamics.phi_norm: expected >= 0, got ", z.phi_norm);
  }
}

}  // namespace ctrlkit::detail

namespace ctrlkit::analysis {

/// Computes the convergence certificate of Theorem 2 (or Theorem 1 when the design has zero
/// dynamics) at one (ε, k(ε)). Every intermediate quantity is returned (see
/// ConvergenceCertificate for the formulas and the equations they implement).
/// \param design gains, unscaled disturbance gains Φ^i, disturbance bound, optional zero dynamics.
/// \param eps ε > 0.
/// \param k k(ε) > 0 (the theorem asks lim ε/k(ε) = 0, e.g. the paper's k = 200 √ε).
/// \param reading which reading of the printed formulas (default: ctrlkit's derivation).
/// \param stated the paper's stated eigenvalue and P, used by the readings named after them.
/// \return the certificate; `Status::not_hurwitz` if some A_L^i is not Hurwitz.
/// \throws ctrlkit::invalid_argument if eps or k is not positive and finite, the design breaks
///         a precondition (sizes of Φ^i, signs of the bounds, no outputs), a stated value the
///         reading uses is not finite (or the eigenvalue not > 0), or corrected_paper_P is asked
///         for a design with zero dynamics.
template <class CompiledOnUse = void>
[[nodiscard]] ConvergenceCertificate certify_convergence(
    const CertificateDesign& design, double eps, double k,
    CertificateReading reading = CertificateReading::corrected, const StatedValues& stated = {}) {
  constexpr const char* func = "ctrlkit::analysis::certify_convergence";
  CTRLKIT_REQUIRE(std::isfinite(eps) && eps > 0.0, func, "eps: expected finite and > 0, got ", eps);
  CTRLKIT_REQUIRE(std::isfinite(k) && k > 0.0, func, "k: expected finite and > 0, got ", k);
  detail::check_certificate_design(design, func);
  using R = CertificateReading;
  const bool stated_eigenvalue =
      reading == R::printed_paper_eigenvalue || reading == R::appendix_paper_eigenvalue;
  const bool printed = stated_eigenvalue || reading == R::printed_corrected_eigenvalue ||
                       reading == R::appendix_corrected_eigenvalue;
  const bool appendix =
      reading == R::appendix_paper_eigenvalue || reading == R::appendix_corrected_eigenvalue;
  if (stated_eigenvalue)
    CTRLKIT_REQUIRE(std::isfinite(stated.lambda_min) && stated.lambda_min > 0.0, func,
                    "stated.lambda_min: expected finite and > 0, got ", stated.lambda_min);
  if (reading == R::corrected_paper_P) {
    CTRLKIT_REQUIRE(std::isfinite(stated.P), func, "stated.P: expected finite, got ", stated.P);
    CTRLKIT_REQUIRE(!design.zero_dynamics, func,
                    "reading corrected_paper_P: expected a design without zero dynamics (Theorem 2), got one "
                    "with zero_dynamics set");
  }

  // Deferred types (core/on_use.hpp): nothing below is compiled unless certify_convergence is called.
  using Matrix = on_use_t<Eigen::MatrixXd, CompiledOnUse>;
  on_use_t<ConvergenceCertificate, CompiledOnUse> c;
  c.eps = eps;
  c.k = k;
  c.theorem = design.zero_dynamics ? 1 : 2;
  c.reading = reading;
  const std::size_t m = design.gains.size();
  const double inf = std::numeric_limits<double>::infinity();
  c.lambda_max_star = 0.0;
  c.lambda_min_star = inf;
  for (std::size_t i = 0; i < m; ++i) {
    const Matrix AL = companion_matrix<CompiledOnUse>(design.gains[i]);
    if (!check_hurwitz<CompiledOnUse>(AL).stable) {
      c.status = Status::not_hurwitz;
      c.lambda_min_star = 0.0;
      c.radius = c.ultimate_bound = inf;
      return c;
    }
    const Eigen::Index r = AL.rows();
    LyapunovResult ly = solve_lyapunov<CompiledOnUse>(AL, Matrix::Identity(r, r));  // (113)
    if (ly.status != Status::success) {
      c.status = ly.status;
      c.lambda_min_star = 0.0;
      c.radius = c.ultimate_bound = inf;
      return c;
    }
    const Eigen::VectorXd ev =
        Eigen::SelfAdjointEigenSolver<Matrix>(ly.X, Eigen::EigenvaluesOnly).eigenvalues();
    const double lmin = stated_eigenvalue ? stated.lambda_min : ev(0);
    c.lambda_min.push_back(lmin);
    c.lambda_max.push_back(ev(r - 1));
    c.lambda_max_star = std::max(c.lambda_max_star, ev(r - 1));  // (116)
    c.lambda_min_star = std::min(c.lambda_min_star, lmin);       // (117)
    c.E_L.push_back(std::move(ly.X));
  }

  // (163): φ^i(ε) = diag(ε, ..., ε^{r_i}) Φ^i, and d_i of (158) with the reading's denominator:
  // ½ ε² λ_min (corrected), (1/(2ε²)) λ_min ((158)/(168) printed), 1/(2 ε² λ_min) ((A93) printed).
  const double quarter_over_c = 1.0 / (4.0 * design.young_weight);  // 529/46 for c = 1/46
  double penalty_sum = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    // ψ = φ/ε = ‖diag(1, ε, ..., ε^{r_i - 1}) Φ^i‖₂: the corrected d_i has φ²/ε² = ψ², which stays finite
    // where ε² underflows (ε below ~1e-162, where φ² / (½ ε² λ) used to be 0/0).
    double psi = 0.0;
    if (!design.disturbance_gains.empty() && design.disturbance_gains[i].size() > 0) {
      Matrix F = design.disturbance_gains[i];
      double scale = 1.0;
      for (Eigen::Index j = 0; j < F.rows(); ++j, scale *= eps) F.row(j) *= scale;
      // ‖F‖₂ from the largest eigenvalue of G Gᵀ, G = F / max|F_ij| (no under- or overflow in the
      // square): accurate to a few ε relative, and one eigensolver type per program instead of an SVD.
      const double largest = F.cwiseAbs().maxCoeff();
      if (largest > 0.0) {
        const Matrix G = F / largest;
        const Matrix GGt = G * G.transpose();
        psi = largest *
              std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Matrix>(GGt, Eigen::EigenvaluesOnly)
                                          .eigenvalues()(F.rows() - 1)));
      }
    }
    const double phi = eps * psi;
    const double e_norm = c.lambda_max[i];  // ‖E‖₂ of a symmetric positive definite E
    const double lmin = c.lambda_min[i];
    // φ² / denominator with the ε² of φ² cancelled: ψ² · (2/λ, 2ε²·ε²/λ, 2ε²·ε² λ) for the corrected,
    // printed and appendix readings (denominators ½ ε² λ, λ/(2ε²), 1/(2ε²λ)).
    const double e2 = eps * eps;
    const double factor = appendix ? 2.0 * e2 * e2 * lmin : printed ? 2.0 * e2 * e2 / lmin : 2.0 / lmin;
    const double d = quarter_over_c * k * psi * psi * e_norm * e_norm * factor;
    c.phi_norm.push_back(phi);
    c.disturbance_penalty.push_back(d);
    penalty_sum += d;
  }
  c.P = reading == R::corrected_paper_P ? stated.P
                                        : 1.0 / (eps * c.lambda_max_star) - penalty_sum;  // (158)/(168)/(A93)

  const double w2 = design.disturbance_bound * design.disturbance_bound;
  const double kmin = 0.5 * k * c.lambda_min_star, kmax = 0.5 * k * c.lambda_max_star;
  if (design.zero_dynamics) {
    const ZeroDynamicsBounds& z = *design.zero_dynamics;
    c.P11 = z.decay_rate -
            quarter_over_c * z.delta_n3 * z.delta_n3 / z.delta_n1 * z.phi_norm * z.phi_norm;  // (156)
    c.P12 = -z.delta_n3 * z.lipschitz / std::sqrt(2.0 * k * z.delta_n1 * c.lambda_min_star);  // (157)
    const double half_diff = 0.5 * (c.P11 - c.P);
    const double lam_min_P = 0.5 * (c.P11 + c.P) - std::sqrt(half_diff * half_diff + c.P12 * c.P12);
    c.alpha_s = 0.5 * lam_min_P;  // (159): [P11 + P22 - sqrt((P11 - P22)² + 4 P12²)] / 4
    c.P_positive = lam_min_P > 0.0;
    c.S1 = double(m + 1) * design.young_weight * w2;  // (161)
    c.S2 = std::min(z.delta_n1, kmin);                // (162)
    c.Q_max = std::max(z.delta_n2, kmax);             // (166)
  } else {
    c.alpha_s = 0.5 * c.P;  // (A95); (169) prints "s(eps)"
    c.P_positive = c.P > 0.0;
    // (A97): one Young term per output; (171) prints (m + 1)/46, the count of Theorem 1.
    c.S1 = double(printed ? m + 1 : m) * design.young_weight * w2;
    c.S2 = kmin;     // (172)/(A98)
    c.Q_max = kmax;  // (175)
  }
  c.S = 2.0 * c.alpha_s;  // (160)/(A96)
  c.Q_min = c.S2;         // (A117)
  c.S_times_S2 = c.S * c.S2;
  if (c.S > 0.0) {
    c.rate = c.S_times_S2 / c.Q_max;                             // (174)/(A119)
    c.output_rate = 0.5 * c.rate;                                // (A121)
    c.radius = std::sqrt(c.S1 / c.S_times_S2);                   // (176)
    c.ultimate_bound = c.radius * std::sqrt(c.Q_max / c.Q_min);  // (A127)
  } else {
    c.radius = c.ultimate_bound = inf;
  }
  c.condition_holds = c.P_positive && c.S_times_S2 > 1.0;
  // ε or k at the edge of the double range can still meet inf − inf (1/(ε λ*_max) and Σ d_i both
  // overflowing): no certificate rather than a NaN one.
  if (std::isnan(c.P) || std::isnan(c.alpha_s) || std::isnan(c.S_times_S2) || std::isnan(c.rate) ||
      std::isnan(c.radius) || std::isnan(c.ultimate_bound)) {
    c.status = Status::ill_conditioned;
    c.P = c.alpha_s = c.S = c.S_times_S2 = c.rate = c.output_rate = 0.0;
    c.radius = c.ultimate_bound = inf;
    c.P_positive = c.condition_holds = false;
  }
  return c;
}

/// The certificate over a range of ε with k = k_of_eps(ε): rate and radius against ε.
/// \param design as for certify_convergence.
/// \param eps the ε values (each > 0).
/// \param k_of_eps k(ε) > 0, e.g. `[](double e) { return 200 * std::sqrt(e); }`.
/// \param reading, stated as for certify_convergence.
/// \return one certificate per ε, in order.
/// \throws ctrlkit::invalid_argument as certify_convergence, or if k_of_eps is empty.
template <class CompiledOnUse = void>
[[nodiscard]] std::vector<ConvergenceCertificate> sweep_convergence(
    const CertificateDesign& design, const std::vector<double>& eps,
    const std::function<double(double)>& k_of_eps, CertificateReading reading = CertificateReading::corrected,
    const StatedValues& stated = {}) {
  CTRLKIT_REQUIRE(static_cast<bool>(k_of_eps), "ctrlkit::analysis::sweep_convergence",
                  "k_of_eps: expected a callable");
  std::vector<ConvergenceCertificate> out;
  out.reserve(eps.size());
  for (const double e : eps)
    out.push_back(certify_convergence<CompiledOnUse>(design, e, k_of_eps(e), reading, stated));
  return out;
}

/// A printable multi-line report of every quantity of the certificate, with its equation.
/// \param c the certificate.
/// \return the report (ends with a newline).
template <class CompiledOnUse = void>
[[nodiscard]] std::string to_string(const ConvergenceCertificate& c) {
  on_use_t<std::ostringstream, CompiledOnUse> os;
  os.precision(6);
  // "computed", not "success": whether the theorem's condition holds is reported below.
  const std::string outcome = c.status == Status::success
                                  ? std::string("computed (every A_L^i Hurwitz)")
                                  : "status " + std::string(ctrlkit::to_string(c.status));
  os << "Convergence certificate (Theorem " << c.theorem << ", reading " << to_string(c.reading)
     << ") at eps = " << c.eps << ", k = " << c.k << ": " << outcome << "\n";
  for (std::size_t i = 0; i < c.E_L.size(); ++i) {
    os << "  output " << i + 1 << ": E_L = [";
    for (Eigen::Index r = 0; r < c.E_L[i].rows(); ++r) {
      os << (r ? "; " : "");
      for (Eigen::Index s = 0; s < c.E_L[i].cols(); ++s) os << (s ? " " : "") << c.E_L[i](r, s);
    }
    os << "], lambda in [" << c.lambda_min[i] << ", " << c.lambda_max[i] << "]";
    if (i < c.phi_norm.size()) os << ", |phi| = " << c.phi_norm[i] << ", d = " << c.disturbance_penalty[i];
    os << "\n";
  }
  os << "  lambda*_max = " << c.lambda_max_star << " (116), lambda*_min = " << c.lambda_min_star
     << " (117)\n";
  if (c.theorem == 1) os << "  P11 = " << c.P11 << " (156), P12 = " << c.P12 << " (157)\n";
  os << "  P = " << c.P << (c.theorem == 1 ? " (P22, 158)" : " (168)") << ", alpha_s = " << c.alpha_s
     << ", S = " << c.S << "\n";
  os << "  S1 = " << c.S1 << ", S2 = " << c.S2 << ", Q_min = " << c.Q_min << ", Q_max = " << c.Q_max << "\n";
  os << "  S*S2 = " << c.S_times_S2 << (c.S_times_S2 > 1.0 ? " > 1" : " <= 1") << ", P "
     << (c.P_positive ? "> 0" : "not > 0") << ": condition " << (c.condition_holds ? "holds" : "FAILS")
     << "\n";
  os << "  rate S*S2/Q_max = " << c.rate << ", output-error rate S*S2/(2 Q_max) = " << c.output_rate << "\n";
  os << "  radius sqrt(S1/(S*S2)) = " << c.radius
     << ", ultimate bound radius*sqrt(Q_max/Q_min) = " << c.ultimate_bound << "\n";
  return os.str();
}

/// Streams to_string(c).
template <class CompiledOnUse = void>
std::ostream& operator<<(std::ostream& os, const ConvergenceCertificate& c) {
  return os << to_string<CompiledOnUse>(c);
}

}  // namespace ctrlkit::analysis
