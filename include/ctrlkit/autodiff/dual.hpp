// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Forward-mode dual numbers with N directions, nestable, usable as Eigen scalars.
/// The type and its Eigen traits live in this one header: a `Matrix<Dual, ...>` instantiated before
/// `Eigen::NumTraits<Dual>` is specialised would not compile.

#include <array>
#include <cmath>
#include <concepts>
#include <limits>
#include <ostream>
#include <type_traits>

#include <Eigen/Core>

/// Forces inlining of the dual arithmetic: nested duals (e.g. `Dual<Dual<double, 1>, 5>`) exceed GCC's
/// inlining limits, and an out-of-line call per `+=` costs more than the arithmetic it does.
#if defined(__GNUC__)
#define CTRLKIT_AD_INLINE [[gnu::always_inline]] inline
#else
#define CTRLKIT_AD_INLINE inline
#endif

/// Asks GCC to unroll the fixed-size loops over derivative components, so that they vectorise across
/// components (left rolled, the loops over nested duals stay scalar).
#if defined(__GNUC__) && !defined(__clang__)
#define CTRLKIT_AD_UNROLL _Pragma("GCC unroll 16")
#else
#define CTRLKIT_AD_UNROLL
#endif

namespace ctrlkit::ad {

template <class T, int N = 1>
class Dual;

namespace detail {
template <class T>
struct is_dual : std::false_type {};
template <class T, int N>
struct is_dual<Dual<T, N>> : std::true_type {};

/// True if C is T, an arithmetic type, or (recursively) a constant of T's value type.
template <class C, class T>
[[nodiscard]] consteval bool is_dual_constant() {
  if constexpr (std::same_as<C, T> || std::is_arithmetic_v<C>)
    return true;
  else if constexpr (is_dual<T>::value)
    return is_dual_constant<C, typename T::value_type>();
  else
    return false;
}
}  // namespace detail

/// True for `ad::Dual<T, N>` of any `T`, `N`.
template <class T>
concept DualNumber = detail::is_dual<std::remove_cvref_t<T>>::value;

/// A constant that may be mixed with `Dual<T, N>`: `T` itself, an arithmetic type, or a constant of
/// `T` (so `Dual<Dual<S, n>, m>` mixes with `S`: the product scales every component by the constant).
template <class C, class T>
concept DualConstant = detail::is_dual_constant<C, T>();

/// Dual number `a + sum_k d_k eps_k` with `eps_j eps_k = 0`: carries a value and its derivatives
/// along `N` directions. `T` may itself be a `Dual` (nested duals give second derivatives).
template <class T, int N>
class Dual {
  static_assert(N >= 1, "ctrlkit::ad::Dual needs at least one direction");

 public:
  using value_type = T;                 ///< The scalar of the value and of each derivative.
  static constexpr int directions = N;  ///< Number of derivative directions.

  /// Zero.
  constexpr Dual() : value_(0), deriv_{} { deriv_.fill(T(0)); }
  /// A constant: value `a`, zero derivatives.
  template <class C>
  requires DualConstant<C, T>
  constexpr Dual(C a) : value_(T(a)), deriv_{} {  // NOLINT(google-explicit-constructor): a constant is a dual
    deriv_.fill(T(0));
  }
  /// A variable: value `a`, derivative 1 along direction `k`, 0 along the others.
  constexpr Dual(T a, int k) : Dual(a) { deriv_[static_cast<std::size_t>(k)] = T(1); }

  /// Seeds a variable of value `a` and unit derivative along direction `k`.
  [[nodiscard]] static constexpr Dual variable(T a, int k) { return Dual(a, k); }

  /// The value (the function's value at the point).
  ///@{
  [[nodiscard]] constexpr const T& value() const { return value_; }
  [[nodiscard]] constexpr T& value() { return value_; }
  ///@}
  /// Derivative along direction `k`, 0 <= k < N.
  ///@{
  [[nodiscard]] constexpr const T& derivative(int k) const { return deriv_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] constexpr T& derivative(int k) { return deriv_[static_cast<std::size_t>(k)]; }
  ///@}
  /// All N derivatives.
  [[nodiscard]] constexpr const std::array<T, N>& derivatives() const { return deriv_; }

  /// Compound arithmetic with a dual or a constant; derivatives follow the sum, product and quotient rules.
  ///@{

  CTRLKIT_AD_INLINE constexpr Dual& operator+=(const Dual& b) {
    value_ += b.value_;
    CTRLKIT_AD_UNROLL
    for (int k = 0; k < N; ++k) deriv_[k] += b.deriv_[k];
    return *this;
  }
  CTRLKIT_AD_INLINE constexpr Dual& operator-=(const Dual& b) {
    value_ -= b.value_;
    CTRLKIT_AD_UNROLL
    for (int k = 0; k < N; ++k) deriv_[k] -= b.deriv_[k];
    return *this;
  }
  CTRLKIT_AD_INLINE constexpr Dual& operator*=(const Dual& b) {
    CTRLKIT_AD_UNROLL
    for (int k = 0; k < N; ++k) deriv_[k] = deriv_[k] * b.value_ + value_ * b.deriv_[k];
    value_ *= b.value_;
    return *this;
  }
  CTRLKIT_AD_INLINE constexpr Dual& operator/=(const Dual& b) {
    const T inv = T(1) / b.value_;
    value_ *= inv;
    CTRLKIT_AD_UNROLL
    for (int k = 0; k < N; ++k) deriv_[k] = (deriv_[k] - value_ * b.deriv_[k]) * inv;
    return *this;
  }
  // A constant deeper than T is applied level by level (never promoted to a full T first).
  template <class C>
  requires DualConstant<C, T> CTRLKIT_AD_INLINE constexpr Dual& operator+=(const C& c) {
    if constexpr (std::is_arithmetic_v<C> || std::same_as<C, T>)
      value_ += T(c);
    else
      value_ += c;
    return *this;
  }
  template <class C>
  requires DualConstant<C, T> CTRLKIT_AD_INLINE constexpr Dual& operator-=(const C& c) {
    if constexpr (std::is_arithmetic_v<C> || std::same_as<C, T>)
      value_ -= T(c);
    else
      value_ -= c;
    return *this;
  }
  template <class C>
  requires DualConstant<C, T> CTRLKIT_AD_INLINE constexpr Dual& operator*=(const C& c) {
    if constexpr (std::is_arithmetic_v<T> || std::same_as<C, T>) {
      const T s(c);
      value_ *= s;
      CTRLKIT_AD_UNROLL
      for (auto& d : deriv_) d *= s;
    } else {
      value_ *= c;
      CTRLKIT_AD_UNROLL
      for (auto& d : deriv_) d *= c;
    }
    return *this;
  }
  template <class C>
  requires DualConstant<C, T> CTRLKIT_AD_INLINE constexpr Dual& operator/=(const C& c) {
    if constexpr (std::is_arithmetic_v<C> || std::same_as<C, T>)
      return *this *= T(1) / T(c);
    else
      return *this *= C(1) / c;
  }
  ///@}

 private:
  T value_;
  std::array<T, N> deriv_;
};

// ---- arithmetic -------------------------------------------------------------------------------

/// Arithmetic between duals, and between a dual and a constant (`T` or an arithmetic type).
///@{
template <class T, int N>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Dual<T, N> operator+(const Dual<T, N>& a) {
  return a;
}
template <class T, int N>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Dual<T, N> operator-(const Dual<T, N>& a) {
  return Dual<T, N>(0) -= a;
}

template <class T, int N>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Dual<T, N> operator+(Dual<T, N> a, const Dual<T, N>& b) {
  return a += b;
}
template <class T, int N>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Dual<T, N> operator-(Dual<T, N> a, const Dual<T, N>& b) {
  return a -= b;
}
template <class T, int N>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Dual<T, N> operator*(Dual<T, N> a, const Dual<T, N>& b) {
  return a *= b;
}
template <class T, int N>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Dual<T, N> operator/(Dual<T, N> a, const Dual<T, N>& b) {
  return a /= b;
}

template <class T, int N, class C>
requires DualConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Dual<T, N> operator+(Dual<T, N> a, const C& c) { return a += c; }
template <class T, int N, class C>
requires DualConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Dual<T, N> operator+(const C& c, Dual<T, N> a) { return a += c; }
template <class T, int N, class C>
requires DualConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Dual<T, N> operator-(Dual<T, N> a, const C& c) { return a -= c; }
template <class T, int N, class C>
requires DualConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Dual<T, N> operator-(const C& c, const Dual<T, N>& a) {
  return Dual<T, N>(c) -= a;
}
template <class T, int N, class C>
requires DualConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Dual<T, N> operator*(Dual<T, N> a, const C& c) { return a *= c; }
template <class T, int N, class C>
requires DualConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Dual<T, N> operator*(const C& c, Dual<T, N> a) { return a *= c; }
template <class T, int N, class C>
requires DualConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Dual<T, N> operator/(Dual<T, N> a, const C& c) { return a /= c; }
template <class T, int N, class C>
requires DualConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Dual<T, N> operator/(const C& c, const Dual<T, N>& a) {
  return Dual<T, N>(c) /= a;
}

///@}

/// Comparisons look at values only (for pivoting and value-based branches in generic code).
///@{
template <class T, int N>
[[nodiscard]] constexpr bool operator==(const Dual<T, N>& a, const Dual<T, N>& b) {
  return a.value() == b.value();
}
template <class T, int N>
[[nodiscard]] constexpr auto operator<=>(const Dual<T, N>& a, const Dual<T, N>& b) {
  return a.value() <=> b.value();
}
template <class T, int N, class C>
requires DualConstant<C, T>
[[nodiscard]] constexpr bool operator==(const Dual<T, N>& a, const C& c) { return a.value() == T(c); }
template <class T, int N, class C>
requires DualConstant<C, T>
[[nodiscard]] constexpr auto operator<=>(const Dual<T, N>& a, const C& c) { return a.value() <=> T(c); }

///@}

/// Prints `value [d0, d1, ...]`.
template <class T, int N>
std::ostream& operator<<(std::ostream& os, const Dual<T, N>& a) {
  os << a.value() << " [";
  for (int k = 0; k < N; ++k) os << (k ? ", " : "") << a.derivative(k);
  return os << "]";
}

// ---- value access -----------------------------------------------------------------------------

/// The value of a scalar, one level down: `value(Dual<T>) -> T`, `value(double) -> double`.
template <class S>
[[nodiscard]] constexpr auto value(const S& x) {
  if constexpr (DualNumber<S>)
    return x.value();
  else
    return x;
}
/// The innermost `double` of a (possibly nested) scalar.
template <class S>
[[nodiscard]] constexpr double scalar_value(const S& x) {
  if constexpr (DualNumber<S>)
    return scalar_value(x.value());
  else
    return static_cast<double>(x);
}

namespace detail {
/// f(a) with f(a.value) = fa and f'(a.value) = dfa: the chain rule.
template <class T, int N>
[[nodiscard]] constexpr Dual<T, N> chain(const Dual<T, N>& a, const T& fa, const T& dfa) {
  Dual<T, N> r(fa);
  for (int k = 0; k < N; ++k) r.derivative(k) = dfa * a.derivative(k);
  return r;
}

/// sin(x) and cos(x) together. For a dual, each nesting level evaluates the pair of its value once
/// and applies the chain rule to both, so a k-fold nested dual costs one sin/cos pair of its innermost
/// scalar (separate `sin` and `cos` at every level would cost 2^k pairs).
template <class S>
constexpr void sin_cos(const S& x, S& s, S& c) {
  if constexpr (DualNumber<S>) {
    using T = typename S::value_type;
    T sv, cv;
    sin_cos(x.value(), sv, cv);
    s = S(sv);
    c = S(cv);
    for (int k = 0; k < S::directions; ++k) {
      s.derivative(k) = cv * x.derivative(k);
      c.derivative(k) = -(sv * x.derivative(k));
    }
  } else {
    using std::cos, std::sin;
    s = S(sin(x));
    c = S(cos(x));
  }
}
}  // namespace detail

// ---- elementary functions (found by ADL) -------------------------------------------------------

/// Elementary functions of a dual, with exact derivatives by the chain rule. They are found by
/// argument-dependent lookup: write `using std::sin;` (or `using namespace ctrlkit::math;`) then `sin(x)`.
/// `abs` takes the derivative from the positive side at 0; `pow(a, b)` with a dual exponent needs a > 0;
/// `isfinite` checks the value and every derivative.
///@{
template <class T, int N>
[[nodiscard]] Dual<T, N> sin(const Dual<T, N>& a) {
  T s, c;
  detail::sin_cos(a.value(), s, c);  // one pair per nesting level
  return detail::chain(a, s, c);
}
template <class T, int N>
[[nodiscard]] Dual<T, N> cos(const Dual<T, N>& a) {
  T s, c;
  detail::sin_cos(a.value(), s, c);
  return detail::chain(a, c, T(-s));
}
template <class T, int N>
[[nodiscard]] Dual<T, N> tan(const Dual<T, N>& a) {
  using std::tan;
  const T t = tan(a.value());
  return detail::chain(a, t, T(1 + t * t));
}
template <class T, int N>
[[nodiscard]] Dual<T, N> asin(const Dual<T, N>& a) {
  using std::asin, std::sqrt;
  return detail::chain(a, T(asin(a.value())), T(1 / sqrt(1 - a.value() * a.value())));
}
template <class T, int N>
[[nodiscard]] Dual<T, N> acos(const Dual<T, N>& a) {
  using std::acos, std::sqrt;
  return detail::chain(a, T(acos(a.value())), T(-1 / sqrt(1 - a.value() * a.value())));
}
template <class T, int N>
[[nodiscard]] Dual<T, N> atan(const Dual<T, N>& a) {
  using std::atan;
  return detail::chain(a, T(atan(a.value())), T(1 / (1 + a.value() * a.value())));
}
/// atan2(y, x), the angle of (x, y); derivative (x dy - y dx) / (x^2 + y^2).
template <class T, int N>
[[nodiscard]] Dual<T, N> atan2(const Dual<T, N>& y, const Dual<T, N>& x) {
  using std::atan2;
  const T r2 = x.value() * x.value() + y.value() * y.value();
  Dual<T, N> r(T(atan2(y.value(), x.value())));
  for (int k = 0; k < N; ++k)
    r.derivative(k) = (x.value() * y.derivative(k) - y.value() * x.derivative(k)) / r2;
  return r;
}
template <class T, int N, class C>
requires DualConstant<C, T>
[[nodiscard]] Dual<T, N> atan2(const Dual<T, N>& y, const C& x) { return atan2(y, Dual<T, N>(x)); }
template <class T, int N, class C>
requires DualConstant<C, T>
[[nodiscard]] Dual<T, N> atan2(const C& y, const Dual<T, N>& x) { return atan2(Dual<T, N>(y), x); }
template <class T, int N>
[[nodiscard]] Dual<T, N> sinh(const Dual<T, N>& a) {
  using std::cosh, std::sinh;
  return detail::chain(a, T(sinh(a.value())), T(cosh(a.value())));
}
template <class T, int N>
[[nodiscard]] Dual<T, N> cosh(const Dual<T, N>& a) {
  using std::cosh, std::sinh;
  return detail::chain(a, T(cosh(a.value())), T(sinh(a.value())));
}
template <class T, int N>
[[nodiscard]] Dual<T, N> tanh(const Dual<T, N>& a) {
  using std::tanh;
  const T t = tanh(a.value());
  return detail::chain(a, t, T(1 - t * t));
}
template <class T, int N>
[[nodiscard]] Dual<T, N> exp(const Dual<T, N>& a) {
  using std::exp;
  const T e = exp(a.value());
  return detail::chain(a, e, e);
}
template <class T, int N>
[[nodiscard]] Dual<T, N> log(const Dual<T, N>& a) {
  using std::log;
  return detail::chain(a, T(log(a.value())), T(1 / a.value()));
}
template <class T, int N>
[[nodiscard]] Dual<T, N> sqrt(const Dual<T, N>& a) {
  using std::sqrt;
  const T s = sqrt(a.value());
  return detail::chain(a, s, T(0.5 / s));
}
/// |a|; at a = 0 the derivative is taken from the positive side.
template <class T, int N>
[[nodiscard]] Dual<T, N> abs(const Dual<T, N>& a) {
  return a.value() < T(0) ? -a : a;
}
template <class T, int N>
[[nodiscard]] Dual<T, N> abs2(const Dual<T, N>& a) {
  return a * a;
}
/// a^p for a constant exponent.
template <class T, int N, class C>
requires DualConstant<C, T>
[[nodiscard]] Dual<T, N> pow(const Dual<T, N>& a, const C& p) {
  using std::pow;
  const T pp(p);
  return detail::chain(a, T(pow(a.value(), pp)), T(pp * pow(a.value(), T(pp - 1))));
}
/// a^b = exp(b log a), for a > 0.
template <class T, int N>
[[nodiscard]] Dual<T, N> pow(const Dual<T, N>& a, const Dual<T, N>& b) {
  return exp(b * log(a));
}
template <class T, int N, class C>
requires DualConstant<C, T>
[[nodiscard]] Dual<T, N> pow(const C& a, const Dual<T, N>& b) { return exp(b * log(Dual<T, N>(a))); }
template <class T, int N>
[[nodiscard]] bool isfinite(const Dual<T, N>& a) {
  using std::isfinite;
  if (!isfinite(a.value())) return false;
  for (int k = 0; k < N; ++k)
    if (!isfinite(a.derivative(k))) return false;
  return true;
}
template <class T, int N>
[[nodiscard]] bool isnan(const Dual<T, N>& a) {
  using std::isnan;
  return isnan(a.value());
}
template <class T, int N>
[[nodiscard]] bool isinf(const Dual<T, N>& a) {
  using std::isinf;
  return isinf(a.value());
}
// Real scalars for Eigen's generic code.
template <class T, int N>
[[nodiscard]] constexpr const Dual<T, N>& conj(const Dual<T, N>& a) {
  return a;
}
template <class T, int N>
[[nodiscard]] constexpr const Dual<T, N>& real(const Dual<T, N>& a) {
  return a;
}
template <class T, int N>
[[nodiscard]] constexpr Dual<T, N> imag(const Dual<T, N>&) {
  return Dual<T, N>(0);
}

///@}

}  // namespace ctrlkit::ad

namespace ctrlkit::ad::detail {
/// `Eigen::NumTraits` of a real AD scalar `R` made of `T`s: a signed, non-integer scalar that costs
/// `Components` T's to read and to add and `Products` T-multiplications to multiply. Shared by `Dual`,
/// `HessianDual` and `Taylor`, which differ only in these costs.
template <class R, class T, int Components, int Products>
struct AdNumTraits : Eigen::NumTraits<T> {
  using Real = R;
  using NonInteger = R;
  using Nested = R;
  using Literal = R;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = Components * Eigen::NumTraits<T>::ReadCost,
    AddCost = Components * Eigen::NumTraits<T>::AddCost,
    MulCost = Products * Eigen::NumTraits<T>::MulCost,
  };
  static inline R epsilon() { return R(Eigen::NumTraits<T>::epsilon()); }
  static inline R dummy_precision() { return R(Eigen::NumTraits<T>::dummy_precision()); }
  static inline R highest() { return R(Eigen::NumTraits<T>::highest()); }
  static inline R lowest() { return R(Eigen::NumTraits<T>::lowest()); }
  static inline int digits10() { return Eigen::NumTraits<T>::digits10(); }
  static inline R infinity() { return R(Eigen::NumTraits<T>::infinity()); }
  static inline R quiet_NaN() { return R(Eigen::NumTraits<T>::quiet_NaN()); }
};
}  // namespace ctrlkit::ad::detail

namespace Eigen {

/// Eigen traits of a dual number: a real scalar that costs about N+1 of T.
template <class T, int N>
struct NumTraits<ctrlkit::ad::Dual<T, N>>
    : ctrlkit::ad::detail::AdNumTraits<ctrlkit::ad::Dual<T, N>, T, N + 1, 2 * N + 1> {};

/// `Matrix<Dual<T, N>> op Matrix<T>` and the reverse yield duals.
template <class T, int N, typename BinaryOp>
struct ScalarBinaryOpTraits<ctrlkit::ad::Dual<T, N>, T, BinaryOp> {
  using ReturnType = ctrlkit::ad::Dual<T, N>;
};
template <class T, int N, typename BinaryOp>
struct ScalarBinaryOpTraits<T, ctrlkit::ad::Dual<T, N>, BinaryOp> {
  using ReturnType = ctrlkit::ad::Dual<T, N>;
};

}  // namespace Eigen
