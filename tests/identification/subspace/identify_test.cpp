// SPDX-License-Identifier: BSD-3-Clause
#include <algorithm>
#include <complex>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <ctrlkit/lti/detail/eigenvalues.hpp>

#include <ctrlkit/identification/subspace.hpp>
#include <ctrlkit/lti.hpp>
#include <data/subspace/sys4.hpp>
#include <identification/subspace/subspace_data.hpp>
#include <support/test_support.hpp>

namespace {

using ctrlkit::identification::subspace::SubspaceMethod;
using ctrlkit::identification::subspace::SubspaceOptions;
using ctrlkit::testing::near;
using ctrlkit::testing::near_rel;
namespace id = ctrlkit::identification::subspace;
namespace lti = ctrlkit::lti;

// Max over true eigenvalues of the distance to the nearest estimated eigenvalue.
double eigenvalue_error(const Eigen::MatrixXd& a) {
  const Eigen::VectorXcd est = ctrlkit::lti::detail::eigenvalues(a).values;
  const std::vector<std::complex<double>> truth{{0.85, 0.35}, {0.85, -0.35}, {0.6, 0.0}, {-0.5, 0.0}};
  double worst = 0.0;
  for (const auto& l : truth) {
    double best = 1e300;
    for (Eigen::Index i = 0; i < est.size(); ++i) best = std::min(best, std::abs(est(i) - l));
    worst = std::max(worst, best);
  }
  return worst;
}

struct Sys4Case {
  Eigen::Index n_est;
  double eig_error;  // SLICOT (README table)
  double fit1, fit2;
};

class Sys4Identification : public ::testing::TestWithParam<std::tuple<Sys4Case, SubspaceMethod>> {};

// The README's SLICOT figures at N = 1e3 and 1e4 (n = 4, s = 10). A method passes when its eigenvalue error
// is at most SLICOT's (the README gives two significant digits, so 1.0e-3 stands for anything below 1.05e-3)
// and each validation fit (x0 = 0, against the clean output) is at least SLICOT's - 0.05 points.
TEST_P(Sys4Identification, MatchesOrBeatsSlicot) {
  const auto [c, method] = GetParam();
  const auto est = ctrlkit::testing::sys4_record("est_1e4.csv", c.n_est);
  const auto val = ctrlkit::testing::sys4_record("val.csv");
  SubspaceOptions o;
  o.method = method;
  o.order = 4;
  o.block_rows = 10;
  const auto r = id::identify_subspace(est.u, est.y, o);
  EXPECT_EQ(r.status, ctrlkit::Status::success);
  const double err = eigenvalue_error(r.model.A);
  const Eigen::VectorXd fit = lti::fit_percent(val.y_clean, lti::simulate(r.model, val.u));
  RecordProperty("eig_error", std::to_string(err));
  EXPECT_FALSE(r.used_qr);  // noisy data: the streamed Cholesky path is accurate enough
  EXPECT_LT(err, 1.05 * c.eig_error);
  EXPECT_GE(fit(0), c.fit1 - 0.05);
  EXPECT_GE(fit(1), c.fit2 - 0.05);
}

INSTANTIATE_TEST_SUITE_P(SlicotTable, Sys4Identification,
                         ::testing::Combine(::testing::Values(Sys4Case{1000, 2.0e-3, 99.611, 99.413},
                                                              Sys4Case{10000, 1.0e-3, 99.873, 99.858}),
                                            ::testing::Values(SubspaceMethod::n4sid, SubspaceMethod::moesp,
                                                              SubspaceMethod::cva)));

// Noise-free sys4 data: white N(0, 1) inputs, x0 = 0.
struct CleanData {
  Eigen::MatrixXd u, y;
};
CleanData clean_sys4(Eigen::Index n, std::uint64_t seed = 7) {
  auto gen = ctrlkit::testing::rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::MatrixXd u(n, 2);
  for (Eigen::Index k = 0; k < n; ++k) u.row(k) << nd(gen), nd(gen);
  return {u, lti::simulate(ctrlkit::testing::sys4(), u)};
}

Eigen::VectorXd sorted_eigenvalues(const Eigen::MatrixXd& a) {
  const Eigen::VectorXcd e = ctrlkit::lti::detail::eigenvalues(a).values;
  std::vector<std::complex<double>> v(e.data(), e.data() + e.size());
  std::sort(v.begin(), v.end(),
            [](auto x, auto y) { return x.real() != y.real() ? x.real() < y.real() : x.imag() < y.imag(); });
  Eigen::VectorXd out(2 * e.size());
  for (std::size_t i = 0; i < v.size(); ++i) out.segment(2 * Eigen::Index(i), 2) << v[i].real(), v[i].imag();
  return out;
}

// On exact data every method recovers the system up to similarity: the Markov parameters D, CB, CAB, ...
// (similarity invariants) agree with sys4's to 1e-8 (the rank decision removes exact zeros; what is left is
// rounding in a QR of a 1961 x 80 matrix with condition ~1e4, well below 1e-8), and with one another.
TEST(IdentifySubspace, RecoversNoiseFreeSystemUpToSimilarity) {
  const auto d = clean_sys4(2000);
  const Eigen::MatrixXd h_true = lti::markov_parameters(ctrlkit::testing::sys4(), 30);
  std::vector<Eigen::VectorXd> eigs;
  for (auto method : {SubspaceMethod::n4sid, SubspaceMethod::moesp, SubspaceMethod::cva}) {
    SubspaceOptions o;
    o.method = method;
    o.order = 4;
    const auto r = id::identify_subspace(d.u, d.y, o);
    EXPECT_TRUE(r.used_qr) << "exact data make the correlation singular: Cholesky must hand over to QR";
    EXPECT_TRUE(ctrlkit::testing::near(lti::markov_parameters(r.model, 30), h_true, 1e-8));
    EXPECT_TRUE(ctrlkit::testing::near(r.model.x0, Eigen::VectorXd::Zero(4), 1e-8));
    eigs.push_back(sorted_eigenvalues(r.model.A));
  }
  EXPECT_TRUE(ctrlkit::testing::near(eigs[0], eigs[1], 1e-8));
  EXPECT_TRUE(ctrlkit::testing::near(eigs[0], eigs[2], 1e-8));
  EXPECT_TRUE(ctrlkit::testing::near(eigs[0], sorted_eigenvalues(ctrlkit::testing::sys4().A), 1e-8));
}

// The automatic order rule (largest log-gap of the singular values) finds n = 4 on exact data, where
// singular values 5..20 are rounding-level.
TEST(IdentifySubspace, AutomaticOrderFindsFourOnExactData) {
  const auto d = clean_sys4(1500);
  const auto r = id::identify_subspace(d.u, d.y);
  EXPECT_TRUE(r.order_automatic);
  EXPECT_EQ(r.order, 4);
  EXPECT_LT(r.singular_values(4), 1e-10 * r.singular_values(3));
}

// Every admissible (n, s) works for every method, n <= 2 included (where SLICOT's MOESP path fails): the
// identified model is finite and its simulation error is no larger than that of the zero model.
TEST(IdentifySubspace, EveryAdmissibleOrderAndHorizonWorks) {
  const auto est = ctrlkit::testing::sys4_record("est_1e4.csv", 1000);
  for (Eigen::Index s : {2, 3, 5, 10})
    for (Eigen::Index n = 1; n <= 2 * (s - 1); ++n)
      for (auto method : {SubspaceMethod::n4sid, SubspaceMethod::moesp, SubspaceMethod::cva}) {
        SubspaceOptions o;
        o.method = method;
        o.order = n;
        o.block_rows = s;
        const auto r = id::identify_subspace(est.u, est.y, o);
        ASSERT_EQ(r.model.A.rows(), n);
        ASSERT_TRUE(r.model.A.allFinite() && r.model.B.allFinite() && r.model.C.allFinite() &&
                    r.model.D.allFinite())
            << "n=" << n << " s=" << s;
        // B, D, x0 minimise the simulation error and θ = 0 is feasible, so the error is at most ||y||.
        const double err = (est.y - lti::simulate(r.model, est.u, r.model.x0)).norm();
        EXPECT_LE(err, est.y.norm() * (1 + 1e-12)) << "n=" << n << " s=" << s << " method=" << int(method);
      }
}

// The streamed correlation + Cholesky factor and the QR factor of the explicit Hankel matrix agree:
// both satisfy L Lᵀ = H Hᵀ / j, checked against the explicit product (relative 1e-12: sums of 1e4 products).
TEST(HankelFactor, CholeskyAndQrGiveTheSameGram) {
  const auto est = ctrlkit::testing::sys4_record("est_1e4.csv");
  const auto fc = id::hankel_factor(est.u, est.y, 5, id::Factorization::cholesky);
  const auto fq = id::hankel_factor(est.u, est.y, 5, id::Factorization::qr);
  EXPECT_FALSE(fc.used_qr);
  EXPECT_TRUE(fq.used_qr);
  const Eigen::MatrixXd gc = fc.L * fc.L.transpose(), gq = fq.L * fq.L.transpose();
  EXPECT_TRUE(ctrlkit::testing::near_rel(gc, gq, 1e-12));
  // Row [U_f; U_p; Y_p; Y_f] order against the explicit Hankel matrix: entry (Y_f first row, U_p first row).
  Eigen::MatrixXd w(est.u.rows(), 4);
  w << est.u, est.y;
  const Eigen::MatrixXd h = id::block_hankel(w, 10);
  const double j = double(h.cols());
  const double yf0_up0 = h.row(5 * 4 + 2).dot(h.row(0)) / j;  // y1 at sample 5, u1 at sample 0
  EXPECT_NEAR(gc(2 * 5 * 2 + 5 * 2, 5 * 2), yf0_up0, 1e-12 * std::abs(gc(0, 0)));
}

// Pushing the record sample by sample or in blocks gives the same correlation as H Hᵀ / j formed explicitly.
TEST(HankelCorrelation, StreamingEqualsExplicitProduct) {
  const auto est = ctrlkit::testing::sys4_record("est_1e4.csv", 1234);
  id::HankelCorrelation a(2, 2, 3), b(2, 2, 3);
  for (Eigen::Index k = 0; k < est.u.rows(); ++k)
    a.push_sample(Eigen::VectorXd(est.u.row(k).transpose()), Eigen::VectorXd(est.y.row(k).transpose()));
  b.push(est.u.topRows(700), est.y.topRows(700));
  b.push(est.u.bottomRows(534), est.y.bottomRows(534));
  Eigen::MatrixXd w(est.u.rows(), 4);
  w << est.u, est.y;
  const Eigen::MatrixXd h = id::block_hankel(w, 6);
  const Eigen::MatrixXd phi = h * h.transpose() / double(h.cols());
  EXPECT_EQ(a.columns(), h.cols());
  EXPECT_TRUE(ctrlkit::testing::near_rel(a.correlation(), phi, 1e-12));
  EXPECT_TRUE(ctrlkit::testing::near_rel(b.correlation(), phi, 1e-12));
  // In a given order (the factor's [U_f; U_p; Y_p; Y_f]): the explicit product's rows and columns permuted,
  // to the same rounding (the same sums, divided by j); an order that is not a permutation throws.
  const std::vector<Eigen::Index> order = id::detail::factor_row_order(2, 2, 3);
  Eigen::MatrixXd permuted(phi.rows(), phi.cols());
  for (Eigen::Index i = 0; i < phi.rows(); ++i)
    for (Eigen::Index k = 0; k < phi.cols(); ++k)
      permuted(i, k) = phi(order[std::size_t(i)], order[std::size_t(k)]);
  EXPECT_TRUE(ctrlkit::testing::near_rel(b.correlation(order), permuted, 1e-12));
  std::vector<Eigen::Index> twice = order;
  twice[1] = twice[0];
  EXPECT_THROW((void)b.correlation(twice), ctrlkit::invalid_argument);
  EXPECT_THROW((void)b.correlation(std::vector<Eigen::Index>(3, 0)), ctrlkit::invalid_argument);
  // A non-finite sample is refused by the vectorised test, and the message names the first bad entry.
  Eigen::MatrixXd bad = est.u.topRows(40);
  bad(9, 1) = -std::numeric_limits<double>::infinity();
  try {
    b.push(bad, est.y.topRows(40));
    ADD_FAILURE() << "push accepted an infinite input";
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(
        std::string(e.what()).find("HankelCorrelation::push: u: expected finite entries, got -inf at (9, 1)"),
        std::string::npos)
        << e.what();
  }
  EXPECT_EQ(b.samples(), est.u.rows());  // nothing of the refused block was taken
}

// Innovations form on noisy data: K solves the filter Riccati equation (residual 1e-10 relative), the
// predictor is stable (A - K C Schur) and one-step-ahead prediction beats simulation on the noisy output.
TEST(IdentifySubspace, KalmanGainSolvesRiccatiAndImprovesPrediction) {
  const auto est = ctrlkit::testing::sys4_record("est_1e4.csv");
  SubspaceOptions o;
  o.order = 4;
  const auto r = id::identify_subspace(est.u, est.y, o);
  ASSERT_EQ(r.noise_status, ctrlkit::Status::success);
  EXPECT_LT(r.riccati_residual, 1e-10);
  const Eigen::MatrixXd ak = r.model.A - r.model.K * r.model.C;
  EXPECT_LT(ctrlkit::lti::detail::spectral_radius(ak), 1.0);
  EXPECT_TRUE(ctrlkit::testing::near(r.model.R, r.model.R.transpose(), 1e-14));
  const Eigen::VectorXd fit_sim = lti::fit_percent(est.y, lti::simulate(r.model, est.u, r.model.x0));
  const Eigen::VectorXd fit_pred = lti::fit_percent(est.y, lti::predict(r.model, est.u, est.y, r.model.x0));
  EXPECT_GE(fit_pred.minCoeff(), fit_sim.minCoeff() - 0.05);
  // Output noise only: the innovation covariance approaches the measurement noise 0.05² var(y_clean).
  const Eigen::VectorXd var =
      (est.y_clean.rowwise() - est.y_clean.colwise().mean()).colwise().squaredNorm() / double(est.y.rows());
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(r.model.R(i, i) / (0.0025 * var(i)), 1.0, 0.1);
}

// On noise-free data the noise covariances vanish; K is reported as not estimable.
TEST(IdentifySubspace, NoiseFreeDataReportSingularNoise) {
  const auto d = clean_sys4(1500);
  SubspaceOptions o;
  o.order = 4;
  const auto r = id::identify_subspace(d.u, d.y, o);
  EXPECT_EQ(r.noise_status, ctrlkit::Status::singular);
  EXPECT_TRUE(r.model.K.isZero());
}

// D = 0 option: on a system with D = 0 the forced estimate stays exact.
TEST(IdentifySubspace, ForcedZeroFeedthrough) {
  auto sys = ctrlkit::testing::sys4();
  sys.D.setZero();
  auto gen = ctrlkit::testing::rng(3);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::MatrixXd u(1500, 2);
  for (Eigen::Index k = 0; k < u.rows(); ++k) u.row(k) << nd(gen), nd(gen);
  const Eigen::MatrixXd y = lti::simulate(sys, u);
  SubspaceOptions o;
  o.order = 4;
  o.estimate_d = false;
  const auto r = id::identify_subspace(u, y, o);
  EXPECT_TRUE(r.model.D.isZero());
  EXPECT_TRUE(
      ctrlkit::testing::near(lti::markov_parameters(r.model, 20), lti::markov_parameters(sys, 20), 1e-8));
}

// Stability enforcement: an unstable fit (order 1 on data from an integrator-like system) is replaced by a
// Schur-stable A and reported.
TEST(IdentifySubspace, StabilityEnforcementIsReported) {
  ctrlkit::lti::StateSpaceModel sys;
  sys.A = Eigen::MatrixXd::Constant(1, 1, 1.02);
  sys.B = Eigen::MatrixXd::Ones(1, 1);
  sys.C = Eigen::MatrixXd::Ones(1, 1);
  sys.D = Eigen::MatrixXd::Zero(1, 1);
  auto gen = ctrlkit::testing::rng(5);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::MatrixXd u(300, 1);
  for (Eigen::Index k = 0; k < u.rows(); ++k) u(k, 0) = nd(gen);
  const Eigen::MatrixXd y = lti::simulate(sys, u);
  SubspaceOptions o;
  o.order = 1;
  o.block_rows = 4;
  const auto free_fit = id::identify_subspace(u, y, o);
  EXPECT_NEAR(free_fit.model.A(0, 0), 1.02, 1e-8);
  EXPECT_FALSE(free_fit.stability_enforced);
  o.enforce_stability = true;
  const auto stable = id::identify_subspace(u, y, o);
  EXPECT_TRUE(stable.stability_enforced);
  EXPECT_LT(stable.spectral_radius, 1.0);
}

void expect_error(const Eigen::MatrixXd& u, const Eigen::MatrixXd& y, const SubspaceOptions& o,
                  const std::string& what) {
  try {
    (void)id::identify_subspace(u, y, o);
    ADD_FAILURE() << "no exception, expected: " << what;
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(IdentifySubspace, BadInputGivesClearErrors) {
  const auto est = ctrlkit::testing::sys4_record("est_1e4.csv", 1000);
  SubspaceOptions o;
  expect_error(est.u.topRows(50), est.y.topRows(50), o, "too few samples for block_rows = 10");
  expect_error(est.u, est.y.topRows(999), o, "u and y: expected the same number of samples");
  Eigen::MatrixXd bad = est.y;
  bad(17, 1) = std::numeric_limits<double>::quiet_NaN();
  expect_error(est.u, bad, o, "y: expected finite entries, got nan at (17, 1)");
  Eigen::MatrixXd constant = Eigen::MatrixXd::Ones(1000, 2);
  expect_error(constant, est.y, o, "u: not persistently exciting of order 2s = 20");
  o.order = 19;
  expect_error(est.u, est.y, o, "order: expected 0 (automatic) or 1..p(s-1) = 18, got 19");
  o.order = 4;
  o.block_rows = 1;
  expect_error(est.u, est.y, o, "block_rows: expected >= 2, got 1");
  // Data at 1e200: the correlation overflows; the message names the data's scale (it used to blame A and
  // C inside an internal class).
  o.block_rows = 10;
  expect_error(est.u * 1e200, est.y * 1e200, o, "u, y: too large in magnitude");
  // A huge block_rows used to overflow the size arithmetic (UBSan; found by tests/fuzz/subspace_fuzz.cpp).
  o.order = 0;
  o.block_rows = std::numeric_limits<Eigen::Index>::max();
  expect_error(est.u, est.y, o, "too few samples for block_rows = 9223372036854775807");
  o.block_rows = Eigen::Index(1) << 62;
  EXPECT_THROW((void)id::identify_subspace_streamed(
                   2, 2, [](const id::ChunkSink&) {}, o),
               ctrlkit::invalid_argument);
  // A signal with no column (found by tests/fuzz/hankel_fuzz.cpp: Eigen indexed a null pointer).
  EXPECT_THROW((void)id::block_hankel(Eigen::MatrixXd(30, 0), 3), ctrlkit::invalid_argument);
}

// NaN or Inf in the data of simulate and predict is an error, as in every other entry point (simulate
// used to pass a NaN input through to the output silently).
TEST(ModelUtilities, SimulateAndPredictRejectNonFiniteData) {
  const auto sys = ctrlkit::testing::sys4();
  Eigen::MatrixXd u = Eigen::MatrixXd::Ones(20, 2);
  u(7, 1) = std::numeric_limits<double>::quiet_NaN();
  try {
    (void)lti::simulate(sys, u);
    ADD_FAILURE() << "simulate accepted a NaN input";
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ctrlkit::lti::simulate"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("u: expected finite entries, got"), std::string::npos) << e.what();
  }
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(sys.states(), std::numeric_limits<double>::infinity());
  EXPECT_THROW((void)lti::simulate(sys, Eigen::MatrixXd::Ones(20, 2), x0), ctrlkit::invalid_argument);
  lti::StateSpaceModel with_k = sys;
  with_k.K = Eigen::MatrixXd::Zero(sys.states(), sys.outputs());
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(20, 2);
  y(3, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)lti::predict(with_k, Eigen::MatrixXd::Ones(20, 2), y), ctrlkit::invalid_argument);
}

TEST(ModelUtilities, FitPercentIsHundredForExactAndZeroForMean) {
  Eigen::MatrixXd y(4, 1);
  y << 1, 2, 3, 6;
  EXPECT_NEAR(lti::fit_percent(y, y)(0), 100.0, 1e-12);
  EXPECT_NEAR(lti::fit_percent(y, Eigen::MatrixXd::Constant(4, 1, 3.0))(0), 0.0, 1e-12);
  EXPECT_THROW((void)lti::fit_percent(y, Eigen::MatrixXd::Zero(3, 1)), ctrlkit::invalid_argument);
}

// Frequency response against the Markov-parameter series G(z) = Σ h_k z^{-k} (truncated at 400 terms;
// |λ|max = 0.92, so the tail is below 1e-13).
TEST(ModelUtilities, FrequencyResponseMatchesMarkovSeries) {
  const auto sys = ctrlkit::testing::sys4();
  const Eigen::MatrixXd h = lti::markov_parameters(sys, 400);
  Eigen::VectorXd w(3);
  w << 0.0, 0.7, 3.0;
  const auto g = lti::frequency_response(sys, w);
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    Eigen::MatrixXcd sum = Eigen::MatrixXcd::Zero(2, 2);
    for (Eigen::Index k = 0; k < 400; ++k)
      sum += h.middleRows(2 * k, 2).cast<std::complex<double>>() * std::polar(1.0, -w(i) * double(k));
    EXPECT_LT((g[std::size_t(i)] - sum).cwiseAbs().maxCoeff(), 1e-11);
  }
}

// Two passes over uneven chunks give the batch result: the same correlation (to round-off of a
// different summation order), so the same model. Noisy data keep the Cholesky path (no QR fallback).
TEST(IdentifySubspaceStreamed, EqualsTheBatchIdentification) {
  const auto est = ctrlkit::testing::sys4_record("est_1e4.csv");
  SubspaceOptions o;
  o.order = 4;
  o.factorization = id::Factorization::cholesky;
  const auto batch = id::identify_subspace(est.u, est.y, o);
  ASSERT_FALSE(batch.used_qr);
  int passes = 0;
  const auto streamed =
      id::identify_subspace_streamed(2, 2, ctrlkit::testing::growing_chunks(est, passes), o);
  EXPECT_EQ(passes, 2);
  // Markov parameters and K are similarity invariants up to the basis, which is the same here (same
  // SVD of nearly the same matrix): compare the model directly, relative to its O(1) entries.
  EXPECT_TRUE(
      near_rel(lti::markov_parameters(streamed.model, 20), lti::markov_parameters(batch.model, 20), 1e-9));
  EXPECT_TRUE(near_rel(streamed.singular_values, batch.singular_values, 1e-9));
  EXPECT_TRUE(near_rel(streamed.model.K, batch.model.K, 1e-7));
  EXPECT_TRUE(near_rel(streamed.model.x0, batch.model.x0, 1e-7));
}

TEST(IdentifySubspaceStreamed, RejectsPassesOfDifferentLengthAndQr) {
  const auto est = ctrlkit::testing::sys4_record("est_1e4.csv", 2000);
  SubspaceOptions o;
  o.order = 4;
  int pass = 0;
  const auto shrinking = [&](const id::ChunkSink& sink) {
    const Eigen::Index rows = ++pass == 1 ? 2000 : 1999;
    sink(est.u.topRows(rows), est.y.topRows(rows));
  };
  try {
    (void)id::identify_subspace_streamed(2, 2, shrinking, o);
    ADD_FAILURE() << "no exception";
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the second pass delivered 1999 samples, the first 2000"),
              std::string::npos)
        << e.what();
  }
  o.factorization = id::Factorization::qr;
  EXPECT_THROW((void)id::identify_subspace_streamed(
                   2, 2, [](const id::ChunkSink&) {}, o),
               ctrlkit::invalid_argument);
}

// The accumulator does not care how the record is cut: one push or many give the same least-squares solution.
TEST(InputMatrixAccumulator, ChunkingDoesNotChangeTheEstimate) {
  const auto sys = ctrlkit::testing::sys4();
  const auto est = ctrlkit::testing::sys4_record("est_1e4.csv", 3000);
  const auto whole = id::estimate_bd_x0(sys.A, sys.C, est.u, est.y);
  id::InputMatrixAccumulator acc(sys.A, sys.C, 2);
  for (Eigen::Index k = 0; k < 3000; k += 700) {
    const Eigen::Index rows = std::min<Eigen::Index>(700, 3000 - k);
    acc.push(est.u.middleRows(k, rows), est.y.middleRows(k, rows));
  }
  const auto parts = acc.solve();
  EXPECT_TRUE(near_rel(parts.B, whole.B, 1e-11));
  EXPECT_TRUE(near_rel(parts.D, whole.D, 1e-11));
  EXPECT_TRUE(near_rel(parts.x0, whole.x0, 1e-10));
  // With the true A, C the estimate is the true B, D up to the 5 % output noise over 3000 samples.
  EXPECT_TRUE(near(parts.B, sys.B, 0.05));
  EXPECT_TRUE(near(parts.D, sys.D, 0.05));
}

}  // namespace
