// Compile cost: one PDE-FIND identification, checked against the heat equation that made the data.
#include <cmath>
#include <numbers>

#include <ctrlkit/identification/pde/linear_system.hpp>
#include <ctrlkit/identification/pde/model.hpp>

#include "expect.hpp"

int main() {
  namespace pde = ctrlkit::identification::pde;
  // u = exp(-c t) sin(x) + exp(-4 c t) sin(2 x) on one period solves u_t = c u_xx (two modes, so
  // u_xx is not a multiple of u); spectral x-derivatives are exact, so only the O(dt^2) central
  // difference in t errs (relative (4 c)^2 dt^2 / 6 ~ 2e-5 for dt = 0.005).
  const double c = 0.5, dt = 0.005;
  const int nx = 32, nt = 101;
  Eigen::VectorXd x(nx), t(nt);
  for (int i = 0; i < nx; ++i) x(i) = 2.0 * std::numbers::pi * i / nx;
  for (int j = 0; j < nt; ++j) t(j) = dt * j;
  Eigen::MatrixXd u(nx, nt);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < nt; ++j)
      u(i, j) = std::exp(-c * t(j)) * std::sin(x(i)) + std::exp(-4 * c * t(j)) * std::sin(2 * x(i));
  pde::SystemOptions options;
  options.space.method = pde::DerivativeMethod::spectral;
  options.time.interior_only = true;
  const pde::LinearSystem s =
      pde::build_linear_system(pde::FieldData(x, t, {u}), pde::LibrarySpec{}, options);
  const pde::PdeModel m = pde::identify(s, ctrlkit::identification::sindy::Stlsq{});
  const double error = std::abs(m.coefficient("u_xx") - c);
  if (m.active_terms() != 1) return compile_cost::assert_fail("pde_identify", m.equation().c_str());
  return compile_cost::assert_within("pde_identify, |c - 0.5|", error, 1e-4);
}
