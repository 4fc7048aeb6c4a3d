// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <complex>
#include <cstdio>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/identification/pde.hpp>

#include "identification/pde/pde_test_support.hpp"

namespace {

namespace pde = ctrlkit::identification::pde;
using Truth = std::vector<std::pair<std::string, std::complex<double>>>;

// Identifies `u` with TrainSTRidge and checks: exactly the true terms, each coefficient's relative
// error below `tol`; prints the equation and the errors.
void expect_identified(const char* name, const pde::FieldData& u, const pde::LibrarySpec& spec,
                       const pde::TrainStRidge& tr, const Truth& truth, double tol) {
  const pde::LinearSystem s = pde::build_linear_system(u, spec);
  const pde::PdeModel m = pde::identify(s, tr);
  const std::vector<double> e = pde::relative_errors(m, truth);
  std::printf("%s (%d terms, %lld points): %s\n  relative errors:", name, s.features(),
              static_cast<long long>(s.points()), m.equation(0, 5).c_str());
  for (double v : e) std::printf(" %.3f %%", 100.0 * v);
  std::printf(", mean %.3f %%\n", 100.0 * std::accumulate(e.begin(), e.end(), 0.0) / double(e.size()));
  EXPECT_EQ(m.active_terms(), int(truth.size())) << m.equation();
  for (std::size_t k = 0; k < e.size(); ++k) EXPECT_LT(e[k], tol) << truth[k].first;
}

// Tolerances: the error is the finite-difference truncation error of the data's derivatives (the
// data are noiseless). Measured on these blocks (tests/data/pdefind/README.md): Burgers 0.23 %,
// 0.10 %; KdV 1.25 %, 0.77 %; Schrodinger 0.04 %, 0.04 % (Table 1 of the paper, on the full grids:
// 0.15 %, 1 %, 0.25 % mean). The bound is 2x the largest measured error of each set (rounded up):
// loose enough for other summation orders, tight enough to catch a derivative of the wrong order
// (which changes the errors by orders of magnitude or the terms).

TEST(PdeFindReference, BurgersFromThePapersData) {
  pde::LibrarySpec spec;  // u^0..2 x {1, u_x, u_xx, u_xxx}: 12 terms, as PDE-FIND's notebook
  expect_identified("Burgers", pde_test::load_reference("burgers", false), spec, pde::TrainStRidge{},
                    {{"u u_x", -1.0}, {"u_xx", 0.1}}, 0.005);
}

TEST(PdeFindReference, KdvFromThePapersData) {
  pde::LibrarySpec spec;
  expect_identified("KdV", pde_test::load_reference("kdv", false), spec, pde::TrainStRidge{},
                    {{"u u_x", -6.0}, {"u_xxx", -1.0}}, 0.025);
}

TEST(PdeFindReference, SchrodingerFromThePapersData) {
  const pde::FieldData u = pde_test::load_reference("schrodinger", true);
  pde::LibrarySpec spec;  // {1, u, u^2, |u|^2, V, V u, V^2} x {1, u_x, u_xx}: 21 terms
  spec.derivative_order = 2;
  Eigen::VectorXd v(u.x().size);
  for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = 0.5 * u.x()[i] * u.x()[i];
  spec.known.push_back({"V", v});
  expect_identified("Schrodinger", u, spec, pde::TrainStRidge{}, {{"u_xx", {0.0, 0.5}}, {"V u", {0.0, -1.0}}},
                    0.001);
}

}  // namespace
