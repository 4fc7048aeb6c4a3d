// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Lagrangian mechanics by automatic differentiation: from a user's kinetic energy `T(q, q')` and
/// potential energy `V(q)`, the equations of motion `M(q) q'' + h(q, q') + G(q) = B u + Q(q, q')`,
/// and forward / inverse dynamics for any `LagrangianModel`.

#include <cmath>
#include <concepts>
#include <type_traits>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/autodiff/hessian_dual.hpp>
#include <ctrlkit/autodiff/taylor.hpp>
#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/concepts.hpp>
#include <ctrlkit/core/math.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/models/concepts.hpp>
#include <ctrlkit/models/detail/lagrangian_traits.hpp>
#include <ctrlkit/models/mass_matrix_and_bias.hpp>
#include <ctrlkit/models/planar_links.hpp>

namespace ctrlkit::detail {
/// True if every component of x (value and derivatives, at every nesting level) is exactly zero;
/// false for scalars it cannot look into.
template <class S>
[[nodiscard]] constexpr bool exactly_zero(const S& x) {
  if constexpr (ad::DualNumber<S>) {
    if (!exactly_zero(x.value())) return false;
    for (int k = 0; k < S::directions; ++k)
      if (!exactly_zero(x.derivative(k))) return false;
    return true;
  } else if constexpr (std::is_arithmetic_v<S>) {
    return x == S(0);
  } else {
    return false;
  }
}

/// True if the dual vector q carries no derivative (its outer derivative parts are exactly zero),
/// as for the positions of x + Σ eps_j g_j(x) when g only moves the velocities.
template <class S, int N>
[[nodiscard]] bool constant_dual(const Vector<S, N>& q) {
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < S::directions; ++k)
      if (!exactly_zero(q(i).derivative(k))) return false;
  return true;
}

/// Cholesky factorisation A = L Lᵀ in place, reading only the lower triangle of A: the strict lower
/// triangle receives L's, the diagonal the **reciprocals** 1 / L_ii (so that the solves multiply instead
/// of divide), the strict upper triangle is left as it was. A plain fixed-size column algorithm: at the
/// sizes of mechanical models several times cheaper than `Eigen::LLT`'s blocked-capable kernel.
/// \return false if A is not positive definite (a pivot that is not > 0, e.g. NaN).
template <class T, int N>
[[nodiscard]] bool cholesky_factor_in_place(Matrix<T, N, N>& A) {
  using std::sqrt;
  const int n = static_cast<int>(A.rows());
  for (int j = 0; j < n; ++j) {
    T d = A(j, j);
    for (int k = 0; k < j; ++k) d -= A(j, k) * A(j, k);
    if (!(d > T(0))) return false;
    const T inv = T(1) / sqrt(d);
    A(j, j) = inv;
    for (int i = j + 1; i < n; ++i) {
      T v = A(i, j);
      for (int k = 0; k < j; ++k) v -= A(i, k) * A(j, k);
      A(i, j) = v * inv;
    }
  }
  return true;
}

/// Solves L Lᵀ X = B in place, with the Cholesky factor in `L` as left by `cholesky_factor_in_place`
/// (reciprocal diagonal), by plain substitution loops over all columns at once. For the small
/// fixed sizes of mechanical models this is several times cheaper than Eigen's triangular solves
/// (blocked with packing for a matrix right-hand side, one call per column otherwise).
template <class T, int N, class S, int K>
void cholesky_solve_in_place(const Matrix<T, N, N>& L, Matrix<S, N, K>& B) {
  const int n = static_cast<int>(L.rows()), m = static_cast<int>(B.cols());
  for (int i = 0; i < n; ++i) {  // L Y = B
    for (int k = 0; k < i; ++k)
      for (int c = 0; c < m; ++c) B(i, c) -= L(i, k) * B(k, c);
    for (int c = 0; c < m; ++c) B(i, c) *= L(i, i);
  }
  for (int i = n - 1; i >= 0; --i) {  // Lᵀ X = Y
    for (int k = i + 1; k < n; ++k)
      for (int c = 0; c < m; ++c) B(i, c) -= L(k, i) * B(k, c);
    for (int c = 0; c < m; ++c) B(i, c) *= L(i, i);
  }
}

/// M(q) and bias(q, q') of `model`, by its `mass_matrix_and_bias_forces` if it has one, else by the
/// two members. q and q' may differ in scalar type only if the model accepts that.
template <class Model, class Q, class V, int N>
[[nodiscard]] auto mass_matrix_and_bias(const Model& model, const Vector<Q, N>& q, const Vector<V, N>& qd) {
  if constexpr (requires { model.mass_matrix_and_bias_forces(q, qd); }) {
    return model.mass_matrix_and_bias_forces(q, qd);
  } else {
    using B = typename decltype(model.bias_forces(q, qd))::Scalar;
    return models::MassMatrixAndBias<Q, B, N>{model.mass_matrix(q), model.bias_forces(q, qd)};
  }
}

/// M(q) in the value scalar and the bias forces, for a dual q that carries no derivative
/// (`constant_dual(q)`): q stays plain for the bias forces too if the model accepts q and q' of
/// different scalar types.
template <class Model, class S, int N>
[[nodiscard]] auto mass_matrix_and_bias_at_constant_q(const Model& model, const Vector<S, N>& q,
                                                      const Vector<S, N>& qd) {
  using T = typename S::value_type;
  const Vector<T, N> qv = q.unaryExpr([](const S& a) { return a.value(); });
  if constexpr (requires {
                  { model.bias_forces(qv, qd) } -> std::convertible_to<Vector<S, N>>;
                })
    return mass_matrix_and_bias(model, qv, qd);
  else
    return models::MassMatrixAndBias<T, S, N>{model.mass_matrix(qv), model.bias_forces(q, qd)};
}
}  // namespace ctrlkit::detail

namespace ctrlkit::models {

/// The energies of a mechanical system with `dof` generalized coordinates and `input_dim` inputs,
/// as templates on the scalar (checked with `double` and `ad::Dual<double>`):
/// `kinetic(q, qd)` is T(q, q') [J], which must be a quadratic form `T = ½ q'ᵀ M(q) q'` in q'
/// (true for every scleronomic mechanism), and `potential(q)` is V(q) [J].
/// `kinetic` may also accept q and q' of different scalar types (one a constant of the other, the
/// result in the richer type); `LagrangianSystem` then keeps q plain where it differentiates in q' only
/// and q' plain where it differentiates in q only, which is much cheaper (see `PlanarLinkEnergies`).
/// Optional members: `generalized_force(q, qd)` (non-conservative forces Q(q, q') such as friction,
/// on the right-hand side) and `input_map()` (the constant B, `dof` x `input_dim`; identity if absent).
template <class E>
concept LagrangianEnergies = requires {
  { E::dof } -> std::convertible_to<int>;
  { E::input_dim } -> std::convertible_to<int>;
}
&&requires(const E& e, const Vector<double, E::dof>& q, const Vector<ad::Dual<double>, E::dof>& qa) {
  { e.kinetic(q, q) } -> std::convertible_to<double>;
  { e.potential(q) } -> std::convertible_to<double>;
  { e.kinetic(qa, qa) } -> std::convertible_to<ad::Dual<double>>;
  { e.potential(qa) } -> std::convertible_to<ad::Dual<double>>;
};

/// A mechanical system derived from its energies by automatic differentiation (Euler–Lagrange):
///
///     M(q) q'' + h(q, q') + G(q) = B u + Q(q, q'),
///
/// with `M = ∂²T/∂q'²`, `h = (∂²T/∂q'∂q) q' − ∂T/∂q` (Coriolis and centrifugal terms),
/// `G = ∂V/∂q`. Every member is a template on the scalar `S`, so the derived model can itself be
/// differentiated (for example with `S = ad::Dual<double, N>` by a controller).
/// Satisfies `LagrangianModel`; `bias_forces` is `h + G − Q`.
/// \tparam E the energies, see `LagrangianEnergies`.
///
/// Cost: `mass_matrix` evaluates T once at q' = 0 (T being quadratic in q'), with q' second-order
/// seeded: in `ad::HessianDual<S, dof>` (1 + dof + dof (dof + 1) / 2 numbers) with q plain if the
/// energies accept mixed scalar types, else with q promoted and q' in `Dual<Dual<S, dof>, dof>`
/// ((dof + 1)² numbers). `velocity_terms` differentiates T along the direction s of
/// q(s) = q + s q' (an inner `Dual<S, 1>`), which turns the mixed Hessian into the product
/// `(∂²T/∂q'∂q) q'` directly. If the energies accept mixed scalar types (`kinetic(q, qd)` with q plain
/// and q' dual), q stays an `S` for the mass matrix, and `velocity_terms` is two evaluations: q in
/// `Dual<S, 1>` with q' in `Dual<Dual<S, 1>, dof>` for `(∂²T/∂q'∂q) q'`, and q in `Dual<S, dof>` with
/// q' plain for `∂T/∂q`. Otherwise `velocity_terms` is one
/// evaluation in `Dual<Dual<S, 1>, 2 dof>` (outer: q and q').
///
/// Energies built from link kinematics (`PlanarLinkEnergies`) take a cheaper route to the same
/// equations: the link Jacobian J = ∂(c.o.m. positions, link angles)/∂q by one `Dual<S, dof>` sweep
/// of the kinematics, the velocity-product accelerations J' q' by one `Dual<Dual<S, 1>, 1>` sweep,
/// then M = Jᵀ W J, h = Jᵀ W J' q' and G = Jᵀ (0, m g) with W the masses and inertias.
/// `mass_matrix_and_bias_forces` shares J between M and the bias forces (for the biped about 3x the
/// closed form, against 9x from T and V alone; see docs/performance.md).
template <LagrangianEnergies E>
class LagrangianSystem {
 public:
  /// Number of generalized coordinates.
  static constexpr int dof = E::dof;
  /// Number of inputs u.
  static constexpr int input_dim = E::input_dim;

  /// The system with energies `energies`.
  explicit LagrangianSystem(E energies = E()) : energies_(std::move(energies)) {}

  /// The energies this system was built from.
  [[nodiscard]] const E& energies() const { return energies_; }

  /// Kinetic energy T(q, q') [J].
  template <Scalar S>
  [[nodiscard]] S kinetic_energy(const Vector<S, dof>& q, const Vector<S, dof>& qd) const {
    return energies_.kinetic(q, qd);
  }
  /// Potential energy V(q) [J].
  template <Scalar S>
  [[nodiscard]] S potential_energy(const Vector<S, dof>& q) const {
    return energies_.potential(q);
  }
  /// Total energy T + V [J] (conserved when u = 0 and Q = 0).
  template <Scalar S>
  [[nodiscard]] S total_energy(const Vector<S, dof>& q, const Vector<S, dof>& qd) const {
    return kinetic_energy(q, qd) + potential_energy(q);
  }

  /// Mass (inertia) matrix M(q) = ∂²T/∂q'², symmetric positive definite, `dof` x `dof`.
  /// T is evaluated at q' = 0 (its Hessian in q' does not depend on q' for a quadratic T).
  template <Scalar S>
  [[nodiscard]] Matrix<S, dof, dof> mass_matrix(const Vector<S, dof>& q) const {
    Matrix<S, dof, dof> M;
    if constexpr (from_links) {
      M = link_mass_matrix(energies_.jacobian(q));
    } else if constexpr (ctrlkit::detail::HasHessianDualKinetic<E, S>) {
      using H = ad::HessianDual<S, dof>;
      Vector<H, dof> qdh;
      for (int i = 0; i < dof; ++i) qdh(i) = H(S(0), i);
      const H t = energies_.kinetic(q, qdh);  // q is a constant here: keep it plain
      for (int i = 0; i < dof; ++i)
        for (int j = 0; j < dof; ++j) M(i, j) = t.second_derivative(i, j);
    } else {
      using Inner = ad::Dual<S, dof>;
      using Outer = ad::Dual<Inner, dof>;
      Vector<Outer, dof> qdo, qo;
      for (int i = 0; i < dof; ++i) {
        qdo(i) = Outer(Inner(S(0), i), i);
        qo(i) = Outer(Inner(q(i)));
      }
      const Outer t = energies_.kinetic(qo, qdo);
      for (int i = 0; i < dof; ++i)
        for (int j = 0; j < dof; ++j) M(i, j) = t.derivative(i).derivative(j);
    }
    return M;
  }

  /// Coriolis and centrifugal terms h(q, q') = (∂²T/∂q'∂q) q' − ∂T/∂q, `dof` entries.
  template <Scalar S>
  [[nodiscard]] Vector<S, dof> velocity_terms(const Vector<S, dof>& q, const Vector<S, dof>& qd) const {
    if constexpr (from_links) {
      return link_forces(energies_.jacobian(q), velocity_forces(q, qd));
    } else if constexpr (ctrlkit::detail::HasMixedKinetic<E>) {
      using A = ad::Dual<S, 1>;    // the direction s: q(s) = q + s q'
      using B = ad::Dual<A, dof>;  // ∂/∂q'
      using C = ad::Dual<S, dof>;  // ∂/∂q
      Vector<A, dof> qs;
      Vector<B, dof> qdb;
      Vector<C, dof> qc;
      for (int i = 0; i < dof; ++i) {
        qs(i) = A(q(i));
        qs(i).derivative(0) = qd(i);
        qdb(i) = B(A(qd(i)), i);
        qc(i) = C(q(i), i);
      }
      const B mixed = energies_.kinetic(qs, qdb);  // ∂/∂q'_i d/ds T(q + s q', q') = ((∂²T/∂q'∂q) q')_i
      const C grad = energies_.kinetic(qc, qd);  // ∂T/∂q_i
      Vector<S, dof> h;
      for (int i = 0; i < dof; ++i) h(i) = mixed.derivative(i).derivative(0) - grad.derivative(i);
      return h;
    } else {
      using Inner = ad::Dual<S, 1>;  // the direction s: q(s) = q + s q'
      using Outer = ad::Dual<Inner, 2 * dof>;
      Vector<Outer, dof> qo, qdo;
      for (int i = 0; i < dof; ++i) {
        Inner qi(q(i));
        qi.derivative(0) = qd(i);
        qo(i) = Outer(qi, i);
        qdo(i) = Outer(Inner(qd(i)), dof + i);
      }
      const Outer t = energies_.kinetic(qo, qdo);
      Vector<S, dof> h;
      for (int i = 0; i < dof; ++i) h(i) = t.derivative(dof + i).derivative(0) - t.derivative(i).value();
      return h;
    }
  }

  /// Gravity (potential) forces G(q) = ∂V/∂q, `dof` entries.
  template <Scalar S>
  [[nodiscard]] Vector<S, dof> gravity(const Vector<S, dof>& q) const {
    if constexpr (from_links) {
      return link_forces(energies_.jacobian(q), gravity_loads<S>());
    } else {
      using D = ad::Dual<S, dof>;
      Vector<D, dof> qa;
      for (int i = 0; i < dof; ++i) qa(i) = D(q(i), i);
      const D v = energies_.potential(qa);
      Vector<S, dof> G;
      for (int i = 0; i < dof; ++i) G(i) = v.derivative(i);
      return G;
    }
  }

  /// Non-conservative generalized forces Q(q, q') (zero unless the energies provide
  /// `generalized_force`).
  template <Scalar S>
  [[nodiscard]] Vector<S, dof> generalized_force(const Vector<S, dof>& q, const Vector<S, dof>& qd) const {
    if constexpr (ctrlkit::detail::HasGeneralizedForce<E>)
      return energies_.generalized_force(q, qd);
    else
      return Vector<S, dof>::Constant(S(0));
  }

  /// All forces on the left-hand side except inertia: h(q, q') + G(q) − Q(q, q').
  template <Scalar S>
  [[nodiscard]] Vector<S, dof> bias_forces(const Vector<S, dof>& q, const Vector<S, dof>& qd) const {
    if constexpr (from_links) {
      return link_bias_forces(energies_.jacobian(q), q, qd);
    } else {
      Vector<S, dof> b = velocity_terms(q, qd) + gravity(q);
      if constexpr (ctrlkit::detail::HasGeneralizedForce<E>) b -= energies_.generalized_force(q, qd);
      return b;
    }
  }

  /// M(q) and h(q, q') + G(q) − Q(q, q') together, as `forward_dynamics` needs them: for
  /// `PlanarLinkEnergies` from one link Jacobian, otherwise the two members.
  template <Scalar S>
  [[nodiscard]] MassMatrixAndBias<S, S, dof> mass_matrix_and_bias_forces(const Vector<S, dof>& q,
                                                                         const Vector<S, dof>& qd) const {
    if constexpr (from_links) {
      const Matrix<S, 3 * links, dof> J = energies_.jacobian(q);
      return {link_mass_matrix(J), link_bias_forces(J, q, qd)};
    } else {
      return {mass_matrix(q), bias_forces(q, qd)};
    }
  }

  /// The input map B (`dof` x `input_dim`): the energies' `input_map()`, or the identity.
  [[nodiscard]] Matrix<double, dof, input_dim> input_map() const {
    if constexpr (ctrlkit::detail::HasInputMap<E>) {
      return energies_.input_map();
    } else {
      static_assert(dof == input_dim,
                    "ctrlkit::models::LagrangianSystem: energies without input_map() need input_dim == dof");
      return Matrix<double, dof, input_dim>::Identity();
    }
  }

 private:
  // PlanarLinkEnergies: M, h and G from the link Jacobian J (rows: c.o.m. x, y per link, then the link
  // angles) and the weights w of T = ½ (J q')ᵀ diag(w) (J q'). M = Jᵀ diag(w) J, and each generalized
  // force is Jᵀ f for a force f on the rows (virtual work): f = w ∘ (J' q') for h, the weights m g on
  // the heights for G.
  static constexpr int links = ctrlkit::detail::planar_link_count<E>;
  static constexpr bool from_links = links > 0;

  template <class S>
  [[nodiscard]] Matrix<S, dof, dof> link_mass_matrix(const Matrix<S, 3 * links, dof>& J) const {
    const Vector<double, 3 * links> w = energies_.weights();
    Matrix<S, 3 * links, dof> WJ;
    for (int r = 0; r < 3 * links; ++r)
      for (int j = 0; j < dof; ++j) WJ(r, j) = w(r) * J(r, j);
    Matrix<S, dof, dof> M;
    for (int i = 0; i < dof; ++i)
      for (int j = 0; j <= i; ++j) {
        S m(0);
        for (int r = 0; r < 3 * links; ++r) m += J(r, i) * WJ(r, j);
        M(i, j) = M(j, i) = m;
      }
    return M;
  }
  template <class S>
  [[nodiscard]] static Vector<S, dof> link_forces(const Matrix<S, 3 * links, dof>& J,
                                                  const Vector<S, 3 * links>& f) {
    Vector<S, dof> b;
    for (int j = 0; j < dof; ++j) {
      S s(0);
      for (int r = 0; r < 3 * links; ++r) s += J(r, j) * f(r);
      b(j) = s;
    }
    return b;
  }
  template <class S>
  [[nodiscard]] Vector<S, dof> link_bias_forces(const Matrix<S, 3 * links, dof>& J, const Vector<S, dof>& q,
                                                const Vector<S, dof>& qd) const {
    Vector<S, dof> b = link_forces(J, (velocity_forces(q, qd) + gravity_loads<S>()).eval());
    if constexpr (ctrlkit::detail::HasGeneralizedForce<E>) b -= energies_.generalized_force(q, qd);
    return b;
  }
  template <class S>
  [[nodiscard]] Vector<S, 3 * links> velocity_forces(const Vector<S, dof>& q,
                                                     const Vector<S, dof>& qd) const {
    const Vector<S, 3 * links> a = energies_.velocity_accelerations(q, qd);
    const Vector<double, 3 * links> w = energies_.weights();
    Vector<S, 3 * links> f;
    for (int r = 0; r < 3 * links; ++r) f(r) = w(r) * a(r);
    return f;
  }
  template <class S>
  [[nodiscard]] Vector<S, 3 * links> gravity_loads() const {
    return energies_.gravity_loads().template cast<S>();
  }

  E energies_;
};

/// Forward dynamics of any `LagrangianModel`: q'' = M(q)⁻¹ (B u − bias(q, q')), by a Cholesky
/// solve with M (never an explicit inverse).
/// \param model the mechanical model
/// \param q positions (`dof`)
/// \param qd velocities (`dof`)
/// \param u inputs (`input_dim`)
/// \return the accelerations q'' (`dof`).
/// \throws ctrlkit::invalid_argument if q, q' or u is not finite, or M(q) is not positive definite.
///
/// Cost: one `mass_matrix`, one `bias_forces` (or one `mass_matrix_and_bias_forces` if the model has
/// it, see `MassMatrixAndBias`) and one `dof` x `dof` Cholesky factorisation, always
/// in the value scalar: for a dual or Taylor `S` the derivative parts follow from the same factor
/// (x_k = M₀⁻¹ (r_k − Σ M_j x_(k−j)), forward-mode differentiation of the solve), never from a
/// factorisation in AD arithmetic. When `S` is a dual whose q carries no derivative (exactly zero
/// derivative parts, e.g. q of x + Σ eps_j g_j(x) in `ad::decoupling`), M(q) itself is evaluated in
/// the value scalar, and so are the bias forces if the model accepts q and q' of different scalar
/// types (as `Biped5` does).
template <LagrangianModel Model, Scalar S>
[[nodiscard]] Vector<S, Model::dof> forward_dynamics(const Model& model, const Vector<S, Model::dof>& q,
                                                     const Vector<S, Model::dof>& qd,
                                                     const Vector<S, Model::input_dim>& u) {
  constexpr const char* func = "ctrlkit::models::forward_dynamics";
  constexpr int n = Model::dof;
  bool finite = true;
  for (int i = 0; i < n; ++i)
    finite = finite && std::isfinite(ad::scalar_value(q(i))) && std::isfinite(ad::scalar_value(qd(i)));
  for (int i = 0; i < Model::input_dim; ++i) finite = finite && std::isfinite(ad::scalar_value(u(i)));
  CTRLKIT_REQUIRE(finite, func, "q, qd and u must be finite");
  if constexpr (ad::DualNumber<S>) {
    using T = typename S::value_type;
    constexpr int N = S::directions;
    Vector<S, n> rhs = model.input_map().template cast<S>() * u;
    Matrix<T, n, N + 1> R;  // value and derivative parts of the right-hand side, one per column
    // One solve for both sources of M: in the value scalar (no derivative part) or in S.
    const auto solve = [&](const auto& mb) {
      rhs -= mb.bias_forces;
      for (int i = 0; i < n; ++i) {
        R(i, 0) = rhs(i).value();
        for (int k = 0; k < N; ++k) R(i, k + 1) = rhs(i).derivative(k);
      }
      const auto& M = mb.mass_matrix;
      constexpr bool m_has_derivatives = std::is_same_v<typename std::decay_t<decltype(M)>::Scalar, S>;
      Matrix<T, n, n> L;
      if constexpr (m_has_derivatives)
        L = M.unaryExpr([](const S& a) { return a.value(); });
      else
        L = M;
      CTRLKIT_REQUIRE(ctrlkit::detail::cholesky_factor_in_place(L), func,
                      "the mass matrix is not positive definite");
      if constexpr (m_has_derivatives) {  // forward-mode differentiation of the solve
        Matrix<T, n, 1> x0 = R.col(0);
        ctrlkit::detail::cholesky_solve_in_place(L, x0);
        R.col(0) = x0;
        for (int k = 0; k < N; ++k)
          for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) R(i, k + 1) -= M(i, j).derivative(k) * x0(j);
        Matrix<T, n, N> D = R.template rightCols<N>();
        ctrlkit::detail::cholesky_solve_in_place(L, D);
        R.template rightCols<N>() = D;
      } else {
        ctrlkit::detail::cholesky_solve_in_place(L, R);
      }
    };
    if (ctrlkit::detail::constant_dual(q))
      solve(ctrlkit::detail::mass_matrix_and_bias_at_constant_q(model, q, qd));
    else
      solve(ctrlkit::detail::mass_matrix_and_bias(model, q, qd));
    Vector<S, n> qdd;
    for (int i = 0; i < n; ++i) {
      qdd(i) = S(R(i, 0));
      for (int k = 0; k < N; ++k) qdd(i).derivative(k) = R(i, k + 1);
    }
    return qdd;
  } else if constexpr (ad::TaylorPolynomial<S>) {
    using T = typename S::value_type;
    const auto mb = ctrlkit::detail::mass_matrix_and_bias(model, q, qd);
    const Vector<S, n> rhs = model.input_map().template cast<S>() * u - mb.bias_forces;
    constexpr int K = S::degree;
    const Matrix<S, n, n>& M = mb.mass_matrix;
    Matrix<T, n, n> L = M.unaryExpr([](const S& a) { return T(a[0]); });
    CTRLKIT_REQUIRE(ctrlkit::detail::cholesky_factor_in_place(L), func,
                    "the mass matrix is not positive definite");
    Vector<S, n> qdd;
    for (int k = 0; k <= K; ++k) {  // M₀ x_k = r_k − Σ_(j=1..k) M_j x_(k−j)
      Matrix<T, n, 1> r;
      for (int i = 0; i < n; ++i) {
        T v = rhs(i)[k];
        for (int j = 1; j <= k; ++j)
          for (int l = 0; l < n; ++l) v -= M(i, l)[j] * qdd(l)[k - j];
        r(i) = v;
      }
      ctrlkit::detail::cholesky_solve_in_place(L, r);
      for (int i = 0; i < n; ++i) qdd(i)[k] = r(i);
    }
    return qdd;
  } else {
    auto mb = ctrlkit::detail::mass_matrix_and_bias(model, q, qd);
    const Vector<S, n> rhs = model.input_map().template cast<S>() * u - mb.bias_forces;
    Matrix<S, n, n>& L = mb.mass_matrix;
    CTRLKIT_REQUIRE(ctrlkit::detail::cholesky_factor_in_place(L), func,
                    "the mass matrix is not positive definite");
    Vector<S, n> qdd = rhs;
    ctrlkit::detail::cholesky_solve_in_place(L, qdd);
    return qdd;
  }
}

/// Inverse dynamics of any `LagrangianModel`: the generalized input forces
/// B u = M(q) q'' + bias(q, q') that produce the accelerations `qdd` (for B = I, the torques u).
/// \param model the mechanical model
/// \param q positions (`dof`)
/// \param qd velocities (`dof`)
/// \param qdd accelerations (`dof`)
/// \return `dof` generalized forces [N·m for revolute joints].
template <LagrangianModel Model, Scalar S>
[[nodiscard]] Vector<S, Model::dof> inverse_dynamics(const Model& model, const Vector<S, Model::dof>& q,
                                                     const Vector<S, Model::dof>& qd,
                                                     const Vector<S, Model::dof>& qdd) {
  return model.mass_matrix(q) * qdd + model.bias_forces(q, qd);
}

}  // namespace ctrlkit::models
