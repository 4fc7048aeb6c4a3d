// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <ctrlkit/analysis/convergence_certificate.hpp>
#include <support/test_support.hpp>

namespace {

using ctrlkit::Status;
using namespace ctrlkit::analysis;

// The paper's biped design: 5 outputs θ_i with relative degree 2, α^i = (1000, 1000), and one
// disturbance q_noise_1 = [0, 0.1, 0, ..., 0]ᵀ sin t in the interleaved state (θ1, θ1', ...),
// i.e. 0.1 sin t added to θ1''. Then Φ^1 rows: (∂θ1/∂x) q = 0 and (∂θ1'/∂x) q = 0.1; Φ^i = 0 for
// i >= 2 (θ_i and θ_i' do not depend on x_2 = θ1'). w̄ = sup |sin t| = 1.
CertificateDesign biped_design() {
  CertificateDesign d;
  for (int i = 0; i < 5; ++i) {
    d.gains.push_back(Eigen::Vector2d(1000, 1000));
    d.disturbance_gains.push_back(Eigen::MatrixXd::Zero(2, 1));
  }
  d.disturbance_gains[0](1, 0) = 0.1;
  d.disturbance_bound = 1.0;
  return d;
}

double paper_k(double eps) { return 200.0 * std::sqrt(eps); }

// Closed-form E_L for α = (a, a) (see SolveLyapunov.PaperCompanionMatrixGivesClosedFormEL) and its
// eigenvalues t/2 ± sqrt(((E11 - E22)/2)² + E12²).
struct HandEL {
  double e11, e12, e22, lmin, lmax;
};
HandEL hand_el(double a1, double a2) {
  HandEL h{};
  h.e12 = 1 / (2 * a1);
  h.e22 = (1 + a1) / (2 * a1 * a2);
  h.e11 = (1 + a1) / (2 * a2) + a2 / (2 * a1);
  const double mean = 0.5 * (h.e11 + h.e22), half = 0.5 * (h.e11 - h.e22);
  const double rad = std::sqrt(half * half + h.e12 * h.e12);
  h.lmax = mean + rad;
  h.lmin = (h.e11 * h.e22 - h.e12 * h.e12) / h.lmax;  // det / λ_max: no cancellation
  return h;
}

}  // namespace

// Every field against the hand computation of docs/paper-reproduction.md, at eps = 0.1 and 0.2.
// Tolerances: E_L comes from the Lyapunov solver (relative 1e-12, see its tests); everything
// else is a few flops away from it, so relative 1e-11 covers the propagation.
TEST(CertifyConvergence, BipedDesignReproducesHandComputation) {
  const HandEL h = hand_el(1000, 1000);
  for (const double eps : {0.1, 0.2}) {
    const double k = paper_k(eps);
    const ConvergenceCertificate c = certify_convergence(biped_design(), eps, k);
    ASSERT_EQ(c.status, Status::success);
    EXPECT_EQ(c.theorem, 2);
    ASSERT_EQ(c.E_L.size(), 5u);
    Eigen::Matrix2d E;
    E << h.e11, h.e12, h.e12, h.e22;
    EXPECT_TRUE(ctrlkit::testing::near(c.E_L[3], E, 1e-12));
    EXPECT_NEAR(c.lambda_max_star, h.lmax, 1e-12);
    EXPECT_NEAR(c.lambda_min_star, h.lmin, 1e-12 * h.lmin);
    const double phi = 0.1 * eps * eps;  // ε² (∂θ1'/∂x) q
    EXPECT_NEAR(c.phi_norm[0], phi, 1e-15);
    EXPECT_EQ(c.phi_norm[1], 0.0);
    const double d1 = (529.0 / 46.0) * k * phi * phi * h.lmax * h.lmax / (0.5 * eps * eps * h.lmin);
    const double P = 1 / (eps * h.lmax) - d1;
    EXPECT_NEAR(c.disturbance_penalty[0], d1, 1e-11 * d1);
    EXPECT_NEAR(c.P, P, 1e-11 * std::abs(P));
    EXPECT_NEAR(c.S1, 5.0 / 46.0, 1e-15);
    EXPECT_NEAR(c.S2, 0.5 * k * h.lmin, 1e-11 * c.S2);
    EXPECT_NEAR(c.Q_max, 0.5 * k * h.lmax, 1e-11 * c.Q_max);
    // With the correct λ*_min ~ 5e-4 the disturbance term dominates: P < 0, nothing certified.
    EXPECT_LT(c.P, 0.0);
    EXPECT_FALSE(c.P_positive);
    EXPECT_FALSE(c.condition_holds);
    EXPECT_TRUE(std::isinf(c.radius));
    EXPECT_EQ(c.rate, 0.0);
  }
}

// The paper's printed numbers follow from λ*_min = 0.005 (the mislabelled, mis-scaled eigenvalue
// of (116)) with the correct λ*_max = 1.0005 in 1/(ε λ*_max) and a negligible disturbance term:
// S2 = (k/2) 0.005 = 0.158, S S2 = 9.922 * 0.158 = 1.5677 (printed 1.56), radius
// sqrt(0.1304 / 1.5677) = 0.288. With the eigenvalue ctrlkit computes, S2 is ten times
// smaller and S S2 < 1 even before the disturbance term is subtracted.
TEST(CertifyConvergence, PaperNumbersNeedTheMislabelledEigenvalue) {
  CertificateDesign d = biped_design();
  d.disturbance_gains.clear();  // isolate the eigenvalue effect: no disturbance term in P
  const double eps = 0.1, k = paper_k(eps);
  const ConvergenceCertificate c = certify_convergence(d, eps, k);
  EXPECT_NEAR(c.P, 1 / (eps * c.lambda_max_star), 1e-12);
  EXPECT_NEAR(c.P, 9.995, 5e-4);  // the paper's 9.922 is this minus its disturbance term 0.073
  const double S2_paper = 0.5 * k * 0.005;
  EXPECT_NEAR(S2_paper, 0.158, 5e-4);
  // The paper's 1.56 is 9.922 * 0.158 = 1.5677 truncated (9.922 * 0.158114 = 1.5688).
  EXPECT_NEAR(9.922 * 0.158, 1.5677, 1e-4);
  EXPECT_NEAR(9.922 * S2_paper, 1.5688, 1e-4);
  EXPECT_NEAR(std::sqrt(0.1304 / (9.922 * 0.158)), 0.288, 5e-4);
  EXPECT_NEAR(c.S2, 0.01582, 1e-5);
  EXPECT_LT(c.S_times_S2, 1.0);
  EXPECT_FALSE(c.condition_holds);
}

// Every reading of Theorem 2 against a hand computation at ε = 0.1 and 0.2 for the biped design
// (5 outputs, Φ^1 = [0; 0.1], w̄ = 1, c = 1/46, k = 200 √ε). Each reading's P is written out
// from its printed formula with the closed-form eigenvalues of hand_el: ‖φ^1‖ = 0.1 ε², ‖E_L^1‖ =
// λ_max, and λ the small eigenvalue the reading uses (computed, or the paper's 0.005).
// Tolerances as in BipedDesignReproducesHandComputation (relative 1e-11).
struct HandCertificate {
  double lmin, P, S1;
};
HandCertificate hand_reading(CertificateReading r, double eps, double k, const HandEL& h) {
  const double phi2 = std::pow(0.1 * eps * eps, 2), E2 = h.lmax * h.lmax, a = 1 / (eps * h.lmax);
  const double c529 = 529.0 / 46.0;
  switch (r) {
    case CertificateReading::corrected:  // denominator ½ ε² λ_min, S1 = m/46
      return {h.lmin, a - c529 * k * phi2 * E2 / (0.5 * eps * eps * h.lmin), 5.0 / 46.0};
    case CertificateReading::printed_paper_eigenvalue:  // (168): denominator λ_min / (2ε²); (171) (m+1)/46
      return {0.005, a - c529 * k * phi2 * E2 / (0.005 / (2 * eps * eps)), 6.0 / 46.0};
    case CertificateReading::printed_corrected_eigenvalue:
      return {h.lmin, a - c529 * k * phi2 * E2 / (h.lmin / (2 * eps * eps)), 6.0 / 46.0};
    case CertificateReading::appendix_paper_eigenvalue:  // (A93): denominator 1/(2 ε² λ_min)
      return {0.005, a - c529 * k * phi2 * E2 * 2 * eps * eps * 0.005, 6.0 / 46.0};
    case CertificateReading::appendix_corrected_eigenvalue:
      return {h.lmin, a - c529 * k * phi2 * E2 * 2 * eps * eps * h.lmin, 6.0 / 46.0};
    case CertificateReading::corrected_paper_P:
      return {h.lmin, 9.922, 5.0 / 46.0};
  }
  return {};
}

TEST(CertifyConvergence, EveryReadingReproducesHandComputation) {
  const HandEL h = hand_el(1000, 1000);
  for (const double eps : {0.1, 0.2}) {
    const double k = paper_k(eps);
    for (const CertificateReading r : certificate_readings) {
      SCOPED_TRACE(std::string(to_string(r)) + " at eps = " + std::to_string(eps));
      const HandCertificate hc = hand_reading(r, eps, k, h);
      const ConvergenceCertificate c = certify_convergence(biped_design(), eps, k, r);
      ASSERT_EQ(c.status, Status::success);
      EXPECT_EQ(c.reading, r);
      EXPECT_NEAR(c.lambda_max_star, h.lmax, 1e-12);
      EXPECT_NEAR(c.lambda_min_star, hc.lmin, 1e-12 * hc.lmin);
      EXPECT_NEAR(c.P, hc.P, 1e-11 * std::abs(hc.P));
      EXPECT_NEAR(c.alpha_s, hc.P / 2, 1e-11 * std::abs(hc.P));
      EXPECT_NEAR(c.S, hc.P, 1e-11 * std::abs(hc.P));
      EXPECT_NEAR(c.S1, hc.S1, 1e-15);
      const double S2 = 0.5 * k * hc.lmin, Qmax = 0.5 * k * h.lmax, SS2 = hc.P * S2;
      EXPECT_NEAR(c.S2, S2, 1e-11 * S2);
      EXPECT_NEAR(c.Q_min, S2, 1e-11 * S2);
      EXPECT_NEAR(c.Q_max, Qmax, 1e-11 * Qmax);
      EXPECT_NEAR(c.S_times_S2, SS2, 1e-11 * std::abs(SS2));
      EXPECT_EQ(c.P_positive, hc.P > 0);
      EXPECT_EQ(c.condition_holds, hc.P > 0 && SS2 > 1);
      if (hc.P > 0) {
        const double rate = SS2 / Qmax, radius = std::sqrt(hc.S1 / SS2);
        EXPECT_NEAR(c.rate, rate, 1e-11 * rate);
        EXPECT_NEAR(c.output_rate, rate / 2, 1e-11 * rate);
        EXPECT_NEAR(c.radius, radius, 1e-11 * radius);
        EXPECT_NEAR(c.ultimate_bound, radius * std::sqrt(h.lmax / hc.lmin), 1e-11 * c.ultimate_bound);
      } else {
        EXPECT_EQ(c.rate, 0.0);
        EXPECT_TRUE(std::isinf(c.radius));
        EXPECT_TRUE(std::isinf(c.ultimate_bound));
      }
    }
  }
}

// The printed formulas with the paper's eigenvalue come within rounding of every number of
// Section 4 except P: S1 = 0.1304, S2 = 0.158 and r = 0.288 as printed, α_s = 4.996 and P = 9.992
// against the printed 4.961 and 9.922 (the printed P needs a disturbance term 25 times larger, see
// docs/paper-reproduction.md). Stored values: the hand formulas above at ε = 0.1, 5 digits.
TEST(CertifyConvergence, PrintedReadingWithPaperEigenvalueGivesSection4Numbers) {
  const double eps = 0.1, k = paper_k(eps);
  const ConvergenceCertificate c =
      certify_convergence(biped_design(), eps, k, CertificateReading::printed_paper_eigenvalue);
  EXPECT_NEAR(c.S1, 0.1304, 5e-5);
  EXPECT_NEAR(c.S2, 0.158, 5e-4);
  EXPECT_NEAR(c.radius, 0.288, 1e-3);
  EXPECT_NEAR(c.P, 9.99209, 1e-5);
  EXPECT_NEAR(c.S_times_S2, 1.57989, 1e-5);
  EXPECT_TRUE(c.condition_holds);
  // With the computed eigenvalue the same formulas fail the condition, and keeping the paper's P
  // does not help.
  const ConvergenceCertificate t =
      certify_convergence(biped_design(), eps, k, CertificateReading::printed_corrected_eigenvalue);
  EXPECT_NEAR(t.P, 9.96589, 1e-5);
  EXPECT_LT(t.S_times_S2, 1.0);
  const ConvergenceCertificate q =
      certify_convergence(biped_design(), eps, k, CertificateReading::corrected_paper_P);
  EXPECT_NEAR(q.S_times_S2, 9.922 * 0.5 * k * 5.0025e-4, 1e-6);
  EXPECT_FALSE(q.condition_holds);
  // Other stated values are honoured.
  StatedValues sv;
  sv.P = 2.0;
  EXPECT_EQ(certify_convergence(biped_design(), eps, k, CertificateReading::corrected_paper_P, sv).P, 2.0);
}

TEST(CertifyConvergence, ReadingsRejectUnusableStatedValues) {
  StatedValues bad;
  bad.lambda_min = 0.0;
  EXPECT_THROW(
      (void)certify_convergence(biped_design(), 0.1, 1.0, CertificateReading::printed_paper_eigenvalue, bad),
      ctrlkit::invalid_argument);
  // The corrected reading does not use the stated eigenvalue.
  EXPECT_NO_THROW((void)certify_convergence(biped_design(), 0.1, 1.0, CertificateReading::corrected, bad));
  CertificateDesign d = biped_design();
  ZeroDynamicsBounds z;
  z.delta_n1 = z.delta_n2 = z.delta_n3 = z.decay_rate = 1.0;
  d.zero_dynamics = z;
  EXPECT_THROW((void)certify_convergence(d, 0.1, 1.0, CertificateReading::corrected_paper_P),
               ctrlkit::invalid_argument);
  for (const CertificateReading r : certificate_readings) EXPECT_NE(to_string(r), "unknown");
}

// Identities that tie the fields together, on a design where the condition holds.
TEST(CertifyConvergence, FieldsSatisfyTheirDefiningIdentities) {
  const double eps = 1e-3;
  const ConvergenceCertificate c = certify_convergence(biped_design(), eps, paper_k(eps));
  ASSERT_EQ(c.status, Status::success);
  EXPECT_TRUE(c.P_positive);
  EXPECT_TRUE(c.condition_holds) << c;
  EXPECT_DOUBLE_EQ(c.S, 2 * c.alpha_s);
  EXPECT_DOUBLE_EQ(c.alpha_s, c.P / 2);
  EXPECT_DOUBLE_EQ(c.S_times_S2, c.S * c.S2);
  EXPECT_DOUBLE_EQ(c.rate * c.Q_max, c.S_times_S2);
  EXPECT_DOUBLE_EQ(c.output_rate, c.rate / 2);
  // Square roots and products: a few ulps relative.
  EXPECT_NEAR(c.radius * c.radius * c.S_times_S2, c.S1, 1e-14 * c.S1);
  const double ub2 = c.radius * c.radius * c.Q_max / c.Q_min;
  EXPECT_NEAR(c.ultimate_bound * c.ultimate_bound, ub2, 1e-14 * ub2);
  EXPECT_DOUBLE_EQ(c.Q_min, c.S2);
  EXPECT_DOUBLE_EQ(c.Q_max / c.Q_min, c.lambda_max_star / c.lambda_min_star);
  for (std::size_t i = 0; i < c.E_L.size(); ++i) {
    const Eigen::MatrixXd AL = companion_matrix(Eigen::Vector2d(1000, 1000));
    const Eigen::MatrixXd R = AL.transpose() * c.E_L[i] + c.E_L[i] * AL + Eigen::MatrixXd::Identity(2, 2);
    EXPECT_LT(R.norm(), 1e-12);
  }
}

// Rate and radius against ε for k = 200 √ε: P > 0 needs ε^3.5 below ~1e-5 (ε < 0.038), and
// S S2 ~ 0.05 / √ε > 1 needs ε < ~0.0025.
TEST(SweepConvergence, ConditionHoldsOnlyForSmallEps) {
  const std::vector<double> eps{1e-4, 1e-3, 2e-3, 3e-3, 0.01, 0.05, 0.1, 0.2};
  const auto sweep = sweep_convergence(biped_design(), eps, paper_k);
  ASSERT_EQ(sweep.size(), eps.size());
  for (std::size_t i = 0; i < eps.size(); ++i) {
    EXPECT_EQ(sweep[i].eps, eps[i]);
    EXPECT_DOUBLE_EQ(sweep[i].k, paper_k(eps[i]));
    EXPECT_EQ(sweep[i].condition_holds, eps[i] <= 2e-3) << sweep[i];
    EXPECT_EQ(sweep[i].P_positive, eps[i] <= 0.01) << sweep[i];
  }
  // A smaller ε gives a faster certified rate and a smaller radius.
  EXPECT_GT(sweep[0].rate, sweep[1].rate);
  EXPECT_LT(sweep[0].radius, sweep[1].radius);
}

// Theorem 1 with M_n = 0 decouples: P12 = 0 and α_s = min(P11, P22)/2. With M_n > 0, α_s is
// half the smallest eigenvalue of the 2x2 matrix P.
TEST(CertifyConvergence, ZeroDynamicsUseTheTwoByTwoMatrixOfTheorem1) {
  CertificateDesign d = biped_design();
  ZeroDynamicsBounds z;
  z.delta_n1 = 0.5;
  z.delta_n2 = 2.0;
  z.delta_n3 = 1.5;
  z.decay_rate = 3.0;
  z.lipschitz = 0.0;
  z.phi_norm = 0.2;
  d.zero_dynamics = z;
  const double eps = 1e-3, k = paper_k(eps);
  const ConvergenceCertificate c0 = certify_convergence(d, eps, k);
  EXPECT_EQ(c0.theorem, 1);
  EXPECT_NEAR(c0.P11, 3.0 - (529.0 / 46.0) * 1.5 * 1.5 / 0.5 * 0.04, 1e-13);
  EXPECT_EQ(c0.P12, 0.0);
  EXPECT_NEAR(c0.alpha_s, 0.5 * std::min(c0.P11, c0.P), 1e-12);
  EXPECT_NEAR(c0.S1, 6.0 / 46.0, 1e-15);
  EXPECT_DOUBLE_EQ(c0.S2, std::min(0.5, 0.5 * k * c0.lambda_min_star));
  EXPECT_DOUBLE_EQ(c0.Q_max, std::max(2.0, 0.5 * k * c0.lambda_max_star));
  d.zero_dynamics->lipschitz = 0.7;
  const ConvergenceCertificate c = certify_convergence(d, eps, k);
  EXPECT_NEAR(c.P12, -1.5 * 0.7 / std::sqrt(2 * k * 0.5 * c.lambda_min_star), 1e-13);
  Eigen::Matrix2d P;
  P << c.P11, c.P12, c.P12, c.P;
  // The dynamic-size solver: the suite instantiates it anyway, a 2 x 2 one would cost seconds more.
  const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(P)).eigenvalues()(0);
  EXPECT_NEAR(c.alpha_s, 0.5 * lmin, 1e-10 * std::abs(c.P));
  EXPECT_EQ(c.P_positive, lmin > 0);
}

// Relative degree 3 (gains from poles -1, -2, -3) and an output without disturbance gains.
TEST(CertifyConvergence, HandlesMixedRelativeDegrees) {
  CertificateDesign d;
  d.gains = {gains_from_poles(Eigen::Vector3cd(-1, -2, -3)), Eigen::VectorXd::Constant(1, 4.0)};
  Eigen::MatrixXd F3(3, 2), F1(1, 2);
  F3 << 0, 0, 0, 1, 2, 0;
  F1 << 0, 0;
  d.disturbance_gains = {F3, F1};
  d.disturbance_bound = 0.5;
  const double eps = 0.05;
  const ConvergenceCertificate c = certify_convergence(d, eps, 2.0);
  ASSERT_EQ(c.status, Status::success);
  ASSERT_EQ(c.E_L[0].rows(), 3);
  ASSERT_EQ(c.E_L[1].rows(), 1);
  EXPECT_NEAR(c.E_L[1](0, 0), 1.0 / 8.0, 1e-15);  // -2 * 4 E + 1 = 0
  // φ = diag(ε, ε², ε³) F3 = [[0, 0], [0, ε²], [2ε³, 0]]: singular values ε² and 2ε³.
  EXPECT_NEAR(c.phi_norm[0], std::max(eps * eps, 2 * eps * eps * eps), 1e-16);
  EXPECT_NEAR(c.S1, 2 * 0.25 / 46.0, 1e-15);
}

TEST(CertifyConvergence, NonHurwitzGainsReportStatus) {
  CertificateDesign d;
  d.gains = {Eigen::Vector2d(1000, -1)};
  const ConvergenceCertificate c = certify_convergence(d, 0.1, 1.0);
  EXPECT_EQ(c.status, Status::not_hurwitz);
  EXPECT_FALSE(c.condition_holds);
  EXPECT_TRUE(std::isinf(c.radius));
}

TEST(CertifyConvergence, ReportNamesEveryQuantity) {
  const ConvergenceCertificate c = certify_convergence(biped_design(), 0.1, paper_k(0.1));
  std::ostringstream os;
  os << c;
  const std::string s = os.str();
  EXPECT_EQ(s, to_string(c));
  for (const char* key : {"Theorem 2", "reading corrected", "E_L", "lambda*_max", "lambda*_min",
                          "P =", "alpha_s", "S1", "S2", "Q_max", "S*S2", "rate", "radius", "condition FAILS"})
    EXPECT_NE(s.find(key), std::string::npos) << key << " missing in\n" << s;
}

TEST(CertifyConvergence, RejectsBadArguments) {
  CertificateDesign d = biped_design();
  EXPECT_THROW((void)certify_convergence(d, 0.0, 1.0), ctrlkit::invalid_argument);
  EXPECT_THROW((void)certify_convergence(d, 0.1, -1.0), ctrlkit::invalid_argument);
  d.disturbance_gains[2] = Eigen::MatrixXd::Zero(3, 1);
  try {
    (void)certify_convergence(d, 0.1, 1.0);
    FAIL();
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "ctrlkit::analysis::certify_convergence: disturbance_gains[2]: expected 2 rows (the "
                 "relative degree), got 3");
  }
  CertificateDesign empty;
  EXPECT_THROW((void)certify_convergence(empty, 0.1, 1.0), ctrlkit::invalid_argument);
  EXPECT_THROW((void)sweep_convergence(biped_design(), {0.1}, {}), ctrlkit::invalid_argument);
}

// Gap 9 of docs/errors.md: at ε = 1e-170, ε² underflows and the corrected d_i used to be 0/0, making P,
// α_s, S and S S2 NaN with `success`. With ε² cancelled in d_i, the biped's d_1 = 0.02 q k ε² e²/λ
// underflows to 0 (its true value is ~1e-420) and P = 1/(ε λ*_max) exactly as the hand formula says. With
// Φ's first row nonzero, d_i tends to its ε → 0 limit (1/(4c)) k ‖Φ_0‖² λ_max² (2/λ_min): relative 1e-11
// (the Lyapunov solution's error propagated, as in BipedDesignReproducesHandComputation).
TEST(CertifyConvergence, TinyEpsGivesTheLimitNotNaN) {
  const HandEL h = hand_el(1000, 1000);
  const double eps = 1e-170, k = paper_k(eps);
  const ConvergenceCertificate c = certify_convergence(biped_design(), eps, k);
  EXPECT_EQ(c.status, Status::success);
  EXPECT_EQ(c.disturbance_penalty[0], 0.0);
  EXPECT_NEAR(c.P, 1.0 / (eps * h.lmax), 1e-11 * c.P);
  EXPECT_TRUE(std::isfinite(c.S_times_S2) && std::isfinite(c.radius) && std::isfinite(c.ultimate_bound));
  CertificateDesign d = biped_design();
  d.disturbance_gains[0](0, 0) = 0.3;
  const ConvergenceCertificate l = certify_convergence(d, eps, 1.0);
  EXPECT_EQ(l.status, Status::success);
  const double limit = (46.0 / 4.0) * 0.09 * h.lmax * h.lmax * 2.0 / h.lmin;
  EXPECT_NEAR(l.disturbance_penalty[0], limit, 1e-11 * limit);
  EXPECT_NEAR(l.P, 1.0 / (eps * h.lmax) - limit, 1e-11 * l.P);
}

// Gap 9: ε = 1e-320 and k = 1e308 with a large Φ make 1/(ε λ*_max) and Σ d_i both overflow: P = inf − inf.
// That is not a certificate: `ill_conditioned`, no NaN in the result.
TEST(CertifyConvergence, OverflowingQuantitiesAreIllConditioned) {
  CertificateDesign d = biped_design();
  d.disturbance_gains[0](0, 0) = 1e100;
  const ConvergenceCertificate c = certify_convergence(d, 1e-320, 1e308);
  EXPECT_EQ(c.status, Status::ill_conditioned);
  EXPECT_FALSE(c.condition_holds);
  EXPECT_EQ(c.P, 0.0);
  EXPECT_EQ(c.rate, 0.0);
  EXPECT_TRUE(std::isinf(c.radius));
  for (double v : {c.P, c.alpha_s, c.S, c.S_times_S2, c.rate, c.output_rate}) EXPECT_FALSE(std::isnan(v));
}
