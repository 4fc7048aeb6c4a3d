// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Second-order forward mode with a symmetric Hessian: a number that carries its value, its gradient
/// and the lower triangle of its Hessian along N directions, usable as an Eigen scalar.

#include <array>
#include <cmath>
#include <concepts>
#include <ostream>
#include <type_traits>

#include <Eigen/Core>

#include <ctrlkit/autodiff/dual.hpp>

namespace ctrlkit::ad {

template <class T, int N>
class HessianDual;

/// A constant that may be mixed with `HessianDual<T, N>`: `T` itself or an arithmetic type.
template <class C, class T>
concept HessianDualConstant = std::same_as<C, T> || std::is_arithmetic_v<C>;

/// `a + Σ_k g_k ε_k + ½ Σ_jk H_jk ε_j ε_k`, truncated after the second order: the value, gradient and
/// Hessian of a function of N seeded variables, by forward-mode second-order differentiation.
///
/// It gives what `Dual<Dual<T, N>, N>` gives, in fewer numbers: the Hessian is symmetric, so only its
/// N (N + 1) / 2 lower-triangle entries are stored and propagated, and the gradient is held once instead
/// of twice. For N = 5 that is 21 numbers instead of 36, and a product costs about half as much.
template <class T, int N>
class HessianDual {
  static_assert(N >= 1, "ctrlkit::ad::HessianDual needs at least one direction");

 public:
  using value_type = T;                                    ///< The scalar of every component.
  static constexpr int directions = N;                     ///< Number of seeded variables.
  static constexpr int hessian_entries = N * (N + 1) / 2;  ///< Stored Hessian entries (lower triangle).

  /// Zero.
  constexpr HessianDual() : HessianDual(T(0)) {}
  /// A constant: value `a`, zero gradient and Hessian.
  template <class C>
  requires HessianDualConstant<C, T>
  constexpr HessianDual(C a) : value_(T(a)) {  // NOLINT(google-explicit-constructor): a constant is one
    gradient_.fill(T(0));
    hessian_.fill(T(0));
  }
  /// A variable: value `a`, gradient the unit vector along direction `k`, zero Hessian.
  constexpr HessianDual(T a, int k) : HessianDual(a) { gradient_[static_cast<std::size_t>(k)] = T(1); }

  /// The value.
  [[nodiscard]] constexpr const T& value() const { return value_; }
  /// ∂/∂ε_k, 0 <= k < N.
  [[nodiscard]] constexpr const T& derivative(int k) const { return gradient_[static_cast<std::size_t>(k)]; }
  /// ∂²/∂ε_i∂ε_j (symmetric in i and j), 0 <= i, j < N.
  [[nodiscard]] constexpr const T& second_derivative(int i, int j) const { return hessian_[index(i, j)]; }

  /// Compound arithmetic with a `HessianDual` or a constant: the sum, product and quotient rules to
  /// second order. Safe when `b` is `*this`.
  ///@{
  CTRLKIT_AD_INLINE constexpr HessianDual& operator+=(const HessianDual& b) {
    value_ += b.value_;
    for (int k = 0; k < N; ++k) gradient_[k] += b.gradient_[k];
    for (int k = 0; k < hessian_entries; ++k) hessian_[k] += b.hessian_[k];
    return *this;
  }
  CTRLKIT_AD_INLINE constexpr HessianDual& operator-=(const HessianDual& b) {
    value_ -= b.value_;
    for (int k = 0; k < N; ++k) gradient_[k] -= b.gradient_[k];
    for (int k = 0; k < hessian_entries; ++k) hessian_[k] -= b.hessian_[k];
    return *this;
  }
  CTRLKIT_AD_INLINE constexpr HessianDual& operator*=(const HessianDual& b) {
    // H(ab) = a H(b) + b H(a) + ∇a ∇bᵀ + ∇b ∇aᵀ; each entry reads only its own index and the old
    // gradients and values, which are updated afterwards.
    CTRLKIT_AD_UNROLL
    for (int i = 0; i < N; ++i) {
      T* row = &hessian_[row_start(i)];
      const T* b_row = &b.hessian_[row_start(i)];
      CTRLKIT_AD_UNROLL
      for (int j = 0; j <= i; ++j)
        row[j] = value_ * b_row[j] + b.value_ * row[j] + gradient_[i] * b.gradient_[j] +
                 b.gradient_[i] * gradient_[j];
    }
    for (int k = 0; k < N; ++k) gradient_[k] = value_ * b.gradient_[k] + b.value_ * gradient_[k];
    value_ *= b.value_;
    return *this;
  }
  CTRLKIT_AD_INLINE constexpr HessianDual& operator/=(const HessianDual& b) {
    const T r = T(1) / b.value_;  // 1/x: first derivative −r², second 2 r³
    return *this *= b.chain(r, T(-(r * r)), T(2 * r * r * r));
  }
  template <class C>
  requires HessianDualConstant<C, T> CTRLKIT_AD_INLINE constexpr HessianDual& operator+=(const C& c) {
    value_ += T(c);
    return *this;
  }
  template <class C>
  requires HessianDualConstant<C, T> CTRLKIT_AD_INLINE constexpr HessianDual& operator-=(const C& c) {
    value_ -= T(c);
    return *this;
  }
  template <class C>
  requires HessianDualConstant<C, T> CTRLKIT_AD_INLINE constexpr HessianDual& operator*=(const C& c) {
    const T t(c);
    value_ *= t;
    for (int k = 0; k < N; ++k) gradient_[k] *= t;
    for (int k = 0; k < hessian_entries; ++k) hessian_[k] *= t;
    return *this;
  }
  template <class C>
  requires HessianDualConstant<C, T> CTRLKIT_AD_INLINE constexpr HessianDual& operator/=(const C& c) {
    return *this *= T(1) / T(c);
  }
  ///@}

  /// f(*this) for a function f of one variable with f(value) = f0, f'(value) = f1, f''(value) = f2:
  /// H(f∘a) = f1 H(a) + f2 ∇a ∇aᵀ. The building block of the elementary functions.
  [[nodiscard]] CTRLKIT_AD_INLINE constexpr HessianDual chain(const T& f0, const T& f1, const T& f2) const {
    HessianDual r(f0);
    CTRLKIT_AD_UNROLL
    for (int i = 0; i < N; ++i) {
      const T f2_gi = f2 * gradient_[i];
      CTRLKIT_AD_UNROLL
      for (int j = 0; j <= i; ++j)
        r.hessian_[row_start(i) + j] = f1 * hessian_[row_start(i) + j] + f2_gi * gradient_[j];
    }
    for (int k = 0; k < N; ++k) r.gradient_[k] = f1 * gradient_[k];
    return r;
  }

 private:
  // Row i of the lower triangle starts at i (i + 1) / 2.
  static constexpr std::size_t row_start(int i) { return static_cast<std::size_t>(i * (i + 1) / 2); }
  static constexpr std::size_t index(int i, int j) { return i >= j ? row_start(i) + j : row_start(j) + i; }

  T value_;
  std::array<T, N> gradient_;
  std::array<T, hessian_entries> hessian_;
};

/// Arithmetic between `HessianDual`s and with constants.
///@{
template <class T, int N>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr HessianDual<T, N> operator+(const HessianDual<T, N>& a) {
  return a;
}
template <class T, int N>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr HessianDual<T, N> operator-(const HessianDual<T, N>& a) {
  return HessianDual<T, N>(0) -= a;
}
template <class T, int N>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr HessianDual<T, N> operator+(HessianDual<T, N> a,
                                                                      const HessianDual<T, N>& b) {
  return a += b;
}
template <class T, int N>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr HessianDual<T, N> operator-(HessianDual<T, N> a,
                                                                      const HessianDual<T, N>& b) {
  return a -= b;
}
template <class T, int N>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr HessianDual<T, N> operator*(HessianDual<T, N> a,
                                                                      const HessianDual<T, N>& b) {
  return a *= b;
}
template <class T, int N>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr HessianDual<T, N> operator/(HessianDual<T, N> a,
                                                                      const HessianDual<T, N>& b) {
  return a /= b;
}
template <class T, int N, class C>
requires HessianDualConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr HessianDual<T, N> operator+(HessianDual<T, N> a, const C& c) {
  return a += c;
}
template <class T, int N, class C>
requires HessianDualConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr HessianDual<T, N> operator+(const C& c, HessianDual<T, N> a) {
  return a += c;
}
template <class T, int N, class C>
requires HessianDualConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr HessianDual<T, N> operator-(HessianDual<T, N> a, const C& c) {
  return a -= c;
}
template <class T, int N, class C>
requires HessianDualConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr HessianDual<T, N> operator-(const C& c,
                                                                      const HessianDual<T, N>& a) {
  return HessianDual<T, N>(c) -= a;
}
template <class T, int N, class C>
requires HessianDualConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr HessianDual<T, N> operator*(HessianDual<T, N> a, const C& c) {
  return a *= c;
}
template <class T, int N, class C>
requires HessianDualConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr HessianDual<T, N> operator*(const C& c, HessianDual<T, N> a) {
  return a *= c;
}
template <class T, int N, class C>
requires HessianDualConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr HessianDual<T, N> operator/(HessianDual<T, N> a, const C& c) {
  return a /= c;
}
template <class T, int N, class C>
requires HessianDualConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr HessianDual<T, N> operator/(const C& c,
                                                                      const HessianDual<T, N>& a) {
  return HessianDual<T, N>(c) /= a;
}
///@}

/// Comparisons look at values only, as for `Dual`.
///@{
template <class T, int N>
[[nodiscard]] constexpr bool operator==(const HessianDual<T, N>& a, const HessianDual<T, N>& b) {
  return a.value() == b.value();
}
template <class T, int N>
[[nodiscard]] constexpr auto operator<=>(const HessianDual<T, N>& a, const HessianDual<T, N>& b) {
  return a.value() <=> b.value();
}
template <class T, int N, class C>
requires HessianDualConstant<C, T>
[[nodiscard]] constexpr bool operator==(const HessianDual<T, N>& a, const C& c) { return a.value() == T(c); }
template <class T, int N, class C>
requires HessianDualConstant<C, T>
[[nodiscard]] constexpr auto operator<=>(const HessianDual<T, N>& a, const C& c) {
  return a.value() <=> T(c);
}
///@}

/// Prints `value [gradient] [lower triangle of the Hessian, row by row]`.
template <class T, int N>
std::ostream& operator<<(std::ostream& os, const HessianDual<T, N>& a) {
  os << a.value() << " [";
  for (int k = 0; k < N; ++k) os << (k ? ", " : "") << a.derivative(k);
  os << "] [";
  for (int i = 0; i < N; ++i)
    for (int j = 0; j <= i; ++j) os << (i + j ? ", " : "") << a.second_derivative(i, j);
  return os << "]";
}

/// Elementary functions with exact first and second derivatives, found by argument-dependent lookup
/// like those of `Dual` (`using std::sin;` then `sin(x)`).
///@{
template <class T, int N>
[[nodiscard]] HessianDual<T, N> sin(const HessianDual<T, N>& a) {
  T s, c;
  detail::sin_cos(a.value(), s, c);
  return a.chain(s, c, T(-s));
}
template <class T, int N>
[[nodiscard]] HessianDual<T, N> cos(const HessianDual<T, N>& a) {
  T s, c;
  detail::sin_cos(a.value(), s, c);
  return a.chain(c, T(-s), T(-c));
}
template <class T, int N>
[[nodiscard]] HessianDual<T, N> exp(const HessianDual<T, N>& a) {
  using std::exp;
  const T e = exp(a.value());
  return a.chain(e, e, e);
}
template <class T, int N>
[[nodiscard]] HessianDual<T, N> log(const HessianDual<T, N>& a) {
  using std::log;
  const T r = T(1) / a.value();
  return a.chain(T(log(a.value())), r, T(-(r * r)));
}
template <class T, int N>
[[nodiscard]] HessianDual<T, N> sqrt(const HessianDual<T, N>& a) {
  using std::sqrt;
  const T s = sqrt(a.value());
  const T d = T(0.5) / s;  // (√x)' = 1 / (2 √x), (√x)'' = −1 / (4 x √x)
  return a.chain(s, d, T(-d / (T(2) * a.value())));
}
template <class T, int N>
[[nodiscard]] HessianDual<T, N> atan(const HessianDual<T, N>& a) {
  using std::atan;
  const T r = T(1) / (T(1) + a.value() * a.value());  // atan' = r, atan'' = −2 x r²
  return a.chain(T(atan(a.value())), r, T(-2 * a.value() * r * r));
}
/// a^p for a constant exponent.
template <class T, int N, class C>
requires HessianDualConstant<C, T>
[[nodiscard]] HessianDual<T, N> pow(const HessianDual<T, N>& a, const C& p) {
  using std::pow;
  const T pp(p);
  const T x = a.value();
  return a.chain(T(pow(x, pp)), T(pp * pow(x, T(pp - 1))), T(pp * (pp - 1) * pow(x, T(pp - 2))));
}
template <class T, int N>
[[nodiscard]] bool isfinite(const HessianDual<T, N>& a) {
  using std::isfinite;
  bool finite = isfinite(a.value());
  for (int i = 0; i < N; ++i) {
    finite = finite && isfinite(a.derivative(i));
    for (int j = 0; j <= i; ++j) finite = finite && isfinite(a.second_derivative(i, j));
  }
  return finite;
}
// Real scalars for Eigen's generic code.
template <class T, int N>
[[nodiscard]] constexpr const HessianDual<T, N>& conj(const HessianDual<T, N>& a) {
  return a;
}
template <class T, int N>
[[nodiscard]] constexpr const HessianDual<T, N>& real(const HessianDual<T, N>& a) {
  return a;
}
template <class T, int N>
[[nodiscard]] constexpr HessianDual<T, N> imag(const HessianDual<T, N>&) {
  return HessianDual<T, N>(0);
}
///@}

}  // namespace ctrlkit::ad

namespace Eigen {

/// Eigen traits of a `HessianDual`: a real scalar of 1 + N + N (N + 1) / 2 T's.
template <class T, int N>
struct NumTraits<ctrlkit::ad::HessianDual<T, N>>
    : ctrlkit::ad::detail::AdNumTraits<ctrlkit::ad::HessianDual<T, N>, T, 1 + N + N*(N + 1) / 2,
                                       1 + 2 * N + 2 * N*(N + 1)> {};

/// `Matrix<HessianDual<T, N>> op Matrix<T>` and the reverse yield `HessianDual`s.
template <class T, int N, typename BinaryOp>
struct ScalarBinaryOpTraits<ctrlkit::ad::HessianDual<T, N>, T, BinaryOp> {
  using ReturnType = ctrlkit::ad::HessianDual<T, N>;
};
template <class T, int N, typename BinaryOp>
struct ScalarBinaryOpTraits<T, ctrlkit::ad::HessianDual<T, N>, BinaryOp> {
  using ReturnType = ctrlkit::ad::HessianDual<T, N>;
};

}  // namespace Eigen
