// SPDX-License-Identifier: BSD-3-Clause
#include <algorithm>
#include <complex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/identification/pde.hpp>

#include "identification/pde/pde_test_support.hpp"

namespace {

namespace pde = ctrlkit::identification::pde;

std::vector<std::string> term_names(const std::vector<pde::LibraryTerm>& terms) {
  std::vector<std::string> n;
  for (const pde::LibraryTerm& t : terms) n.push_back(t.name);
  return n;
}

// u = x^2 t on x = 0.5 i (7 nodes), t = 0.2 j (5 nodes): central and one-sided 3-point finite
// differences are exact for quadratics, so u_x = 2 x t, u_xx = 2 t, u_t = x^2 exactly (to rounding).
pde::FieldData quadratic_field() {
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(7, 0.0, 3.0),
                        t = Eigen::VectorXd::LinSpaced(5, 0.0, 0.8);
  Eigen::MatrixXd u(7, 5);
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 5; ++j) u(i, j) = x(i) * x(i) * t(j);
  return pde::FieldData(x, t, {u});
}

TEST(LibraryTerms, NamesProductsOfMonomialsAndDerivatives) {
  pde::LibrarySpec spec;
  spec.degree = 2;
  spec.derivative_order = 2;
  EXPECT_EQ(
      term_names(pde::library_terms(quadratic_field(), spec)),
      (std::vector<std::string>{"1", "u_x", "u_xx", "u", "u u_x", "u u_xx", "u^2", "u^2 u_x", "u^2 u_xx"}));
  spec.constant = false;
  spec.derivative_order = 3;
  spec.degree = 1;
  EXPECT_EQ(term_names(pde::library_terms(quadratic_field(), spec)),
            (std::vector<std::string>{"u_x", "u_xx", "u_xxx", "u", "u u_x", "u u_xx", "u u_xxx"}));
  // Two fields, degree 1, first derivatives: d in {1, u_x, v_x}, m in {1, u, v}.
  const Eigen::MatrixXd z = Eigen::MatrixXd::Zero(7, 5);
  const pde::FieldData uv(Eigen::VectorXd::LinSpaced(7, 0.0, 3.0), Eigen::VectorXd::LinSpaced(5, 0.0, 0.8),
                          {z, z});
  pde::LibrarySpec s2;
  s2.degree = 1;
  s2.derivative_order = 1;
  EXPECT_EQ(term_names(pde::library_terms(uv, s2)),
            (std::vector<std::string>{"1", "u_x", "v_x", "u", "u u_x", "u v_x", "v", "v u_x", "v v_x"}));
}

TEST(LibraryTerms, ComplexFieldsHaveAbsSquaredAndKnownFactors) {
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(7, 0.0, 3.0),
                        t = Eigen::VectorXd::LinSpaced(5, 0.0, 0.8);
  const Eigen::MatrixXd z = Eigen::MatrixXd::Zero(7, 5);
  const pde::FieldData f = pde::FieldData::complex(x, t, {z}, {z});
  pde::LibrarySpec spec;
  spec.degree = 3;
  spec.derivative_order = 0;
  EXPECT_EQ(term_names(pde::library_terms(f, spec)),
            (std::vector<std::string>{"1", "u", "u^2", "|u|^2", "u^3", "|u|^2 u"}));
  spec.degree = 2;
  spec.derivative_order = 1;
  spec.abs_squared = false;
  spec.known.push_back({"V", x});
  EXPECT_EQ(term_names(pde::library_terms(f, spec)),
            (std::vector<std::string>{"1", "u_x", "u", "u u_x", "V", "V u_x", "u^2", "u^2 u_x", "V u",
                                      "V u u_x", "V^2", "V^2 u_x"}));
  spec.known[0].values = x.head(3);
  CTRLKIT_EXPECT_INVALID((void)pde::library_terms(f, spec), "known factor V: expected 7 values");
  spec.known.clear();
  spec.derivative_order = 5;
  CTRLKIT_EXPECT_INVALID((void)pde::library_terms(f, spec), "derivative_order must be in 0..4");
}

TEST(BuildLinearSystem, FeatureValuesEqualHandComputedProducts) {
  const pde::FieldData f = quadratic_field();
  pde::LibrarySpec spec;
  spec.degree = 2;
  spec.derivative_order = 2;
  const pde::LinearSystem s = pde::build_linear_system(f, spec);  // one-sided edges: all 35 points
  ASSERT_EQ(s.points(), 35);
  ASSERT_EQ(s.theta.cols(), 9);
  ASSERT_EQ(s.targets, std::vector<std::string>{"u_t"});
  for (Eigen::Index k = 0; k < s.points(); ++k) {
    const double x = 0.5 * double(s.x_index[std::size_t(k)]), t = 0.2 * double(s.t_index[std::size_t(k)]);
    const double u = x * x * t, ux = 2 * x * t, uxx = 2 * t;
    const double expected[9] = {1, ux, uxx, u, u * ux, u * uxx, u * u, u * u * ux, u * u * uxx};
    for (int j = 0; j < 9; ++j)
      EXPECT_NEAR(s.theta(k, j), expected[j], 1e-12 * (1 + std::abs(expected[j])))
          << s.terms[std::size_t(j)].name;
    EXPECT_NEAR(s.rhs(k, 0), x * x, 1e-12);
  }
  // Interior-only stencils drop the first and last x node (order <= 2) and t node.
  pde::SystemOptions opt;
  opt.space.interior_only = opt.time.interior_only = true;
  const pde::LinearSystem in = pde::build_linear_system(f, spec, opt);
  EXPECT_EQ(in.points(), 5 * 3);
  EXPECT_EQ(in.x_index.front(), 1);
  EXPECT_EQ(in.t_index.back(), 3);
  // A random subsample: distinct points of the region, the same rows as the full system there.
  opt.samples = 9;
  opt.seed = 7;
  const pde::LinearSystem sub = pde::build_linear_system(f, spec, opt);
  ASSERT_EQ(sub.points(), 9);
  for (Eigen::Index k = 0; k < 9; ++k) {
    const Eigen::Index row = (sub.x_index[std::size_t(k)] - 1) + 5 * (sub.t_index[std::size_t(k)] - 1);
    EXPECT_EQ(sub.theta.row(k), in.theta.row(row));
    if (k > 0) {  // sorted and distinct
      EXPECT_GT(row, (sub.x_index[std::size_t(k - 1)] - 1) + 5 * (sub.t_index[std::size_t(k - 1)] - 1));
    }
  }
}

TEST(BuildLinearSystem, ComplexSystemIsStackedRealAndImaginaryParts) {
  // u = (x + i t) on the grid of quadratic_field: |u|^2 = x^2 + t^2, u_x = 1, u_t = i, V = x.
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(7, 0.0, 3.0),
                        t = Eigen::VectorXd::LinSpaced(5, 0.0, 0.8);
  Eigen::MatrixXd re(7, 5), im(7, 5);
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 5; ++j) {
      re(i, j) = x(i);
      im(i, j) = t(j);
    }
  const pde::FieldData f = pde::FieldData::complex(x, t, {re}, {im});
  pde::LibrarySpec spec;
  spec.degree = 3;
  spec.derivative_order = 1;
  spec.known.push_back({"V", x});
  const pde::LinearSystem s = pde::build_linear_system(f, spec);
  const std::vector<std::string> names = term_names(s.terms);
  const auto col = [&](const std::string& n) {
    return Eigen::Index(std::find(names.begin(), names.end(), n) - names.begin());
  };
  const Eigen::Index n = s.points(), p = s.features();
  ASSERT_EQ(s.theta.rows(), 2 * n);
  ASSERT_EQ(s.theta.cols(), 2 * p);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double xv = 0.5 * double(s.x_index[std::size_t(k)]), tv = 0.2 * double(s.t_index[std::size_t(k)]);
    const std::complex<double> u(xv, tv);
    const std::pair<std::string, std::complex<double>> expected[] = {{"|u|^2 u", std::norm(u) * u},
                                                                     {"V u", xv * u},
                                                                     {"u^2 u_x", u * u},
                                                                     {"|u|^2", std::norm(u)},
                                                                     {"V^2 u_x", xv * xv}};
    for (const auto& [name, value] : expected) {
      const Eigen::Index j = col(name);
      ASSERT_LT(j, p) << name;
      // Theta c = Re + i Im with the columns [Re; Im] (coefficient's real part) and [-Im; Re] (imaginary
      // part).
      EXPECT_NEAR(s.theta(k, j), value.real(), 1e-12 * (1 + std::abs(value))) << name;
      EXPECT_NEAR(s.theta(n + k, j), value.imag(), 1e-12 * (1 + std::abs(value))) << name;
      EXPECT_NEAR(s.theta(k, p + j), -value.imag(), 1e-12 * (1 + std::abs(value))) << name;
      EXPECT_NEAR(s.theta(n + k, p + j), value.real(), 1e-12 * (1 + std::abs(value))) << name;
    }
    EXPECT_NEAR(s.rhs(k, 0), 0.0, 1e-12);
    EXPECT_NEAR(s.rhs(n + k, 0), 1.0, 1e-12);
  }
}

TEST(BuildLinearSystem, RejectsALibraryLargerThanThePointsAndEmptyRegions) {
  const pde::FieldData f = quadratic_field();  // 7 x 5 = 35 points
  pde::LibrarySpec spec;
  spec.degree = 4;
  spec.derivative_order = 2;  // 5 x 3 = 15 terms
  pde::SystemOptions opt;
  opt.samples = 10;
  CTRLKIT_EXPECT_INVALID((void)pde::build_linear_system(f, spec, opt),
                         "the library has 15 terms but there are only 10");
  opt.samples = 36;
  CTRLKIT_EXPECT_INVALID((void)pde::build_linear_system(f, spec, opt), "samples must be in [0, 35]");
  opt.samples = 0;
  opt.time = pde::Differentiation{pde::DerivativeMethod::polynomial, false, 3, 3};
  CTRLKIT_EXPECT_INVALID((void)pde::build_linear_system(f, spec, opt), "no grid point left");
}

}  // namespace
