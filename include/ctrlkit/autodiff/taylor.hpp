// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Truncated Taylor polynomials `ad::Taylor<T, K>` (univariate Taylor mode), usable as Eigen scalars.
/// The type and its Eigen traits live in this one header: a `Matrix<Taylor, ...>` instantiated before
/// `Eigen::NumTraits<Taylor>` is specialised would not compile.

#include <array>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <ostream>
#include <type_traits>

#include <Eigen/Core>

#include <ctrlkit/autodiff/dual.hpp>

namespace ctrlkit::ad {

template <class T, int K>
class Taylor;

namespace detail {
template <class T>
struct is_taylor : std::false_type {};
template <class T, int K>
struct is_taylor<Taylor<T, K>> : std::true_type {};
}  // namespace detail

/// True for `ad::Taylor<T, K>` of any `T`, `K`.
template <class T>
concept TaylorPolynomial = detail::is_taylor<std::remove_cvref_t<T>>::value;

/// A constant that may be mixed with `Taylor<T, K>`: `T` itself, or an arithmetic type.
template <class C, class T>
concept TaylorConstant = std::same_as<C, T> || std::is_arithmetic_v<C>;

/// Truncated Taylor polynomial `a(t) = a_0 + a_1 t + ... + a_K t^K` of a scalar function of one real
/// variable `t`, with arithmetic modulo `t^(K+1)`. Evaluating a function `F` on `Taylor` arguments
/// yields the first `K+1` Taylor coefficients of `F(a(t))`: `c_k = (1/k!) d^k/dt^k F(a(t)) |_{t=0}`.
/// `T` may be `double` or an AD type (`Dual<double, N>` carries first derivatives of every
/// coefficient along N other directions). Cost of a product: `(K+1)(K+2)/2` products of `T`.
template <class T, int K>
class Taylor {
  static_assert(K >= 0, "ctrlkit::ad::Taylor needs a non-negative degree");

 public:
  using value_type = T;  ///< the coefficient type
  /// The degree K of the truncation (K + 1 coefficients).
  static constexpr int degree = K;

  /// Zero.
  constexpr Taylor() { c_.fill(T(0)); }
  /// A constant `a`: `a_0 = a`, higher coefficients zero.
  template <class C>
  requires TaylorConstant<C, T>
  constexpr Taylor(C a) {  // NOLINT(google-explicit-constructor): a constant is a Taylor polynomial
    c_.fill(T(0));
    c_[0] = T(a);
  }
  /// The polynomial `a + slope t` (a point moving along a line), truncated at degree K.
  [[nodiscard]] static constexpr Taylor variable(const T& a, const T& slope = T(1)) {
    Taylor r(a);
    if constexpr (K >= 1) r.c_[1] = slope;
    return r;
  }

  /// Coefficient `a_k`, 0 <= k <= K.
  [[nodiscard]] constexpr const T& operator[](int k) const { return c_[static_cast<std::size_t>(k)]; }
  /// Coefficient `a_k`, 0 <= k <= K.
  [[nodiscard]] constexpr T& operator[](int k) { return c_[static_cast<std::size_t>(k)]; }
  /// The value `a_0 = a(0)`.
  [[nodiscard]] constexpr const T& value() const { return c_[0]; }
  /// The value `a_0 = a(0)`.
  [[nodiscard]] constexpr T& value() { return c_[0]; }
  /// The k-th derivative `a^(k)(0) = k! a_k`.
  [[nodiscard]] constexpr T derivative(int k) const {
    T r = (*this)[k];
    for (int j = 2; j <= k; ++j) r *= double(j);
    return r;
  }
  /// All coefficients `a_0..a_K`.
  [[nodiscard]] constexpr const std::array<T, K + 1>& coefficients() const { return c_; }

  /// Compound arithmetic with a Taylor polynomial or a constant (`T` or an arithmetic type), modulo t^(K+1).
  ///@{
  CTRLKIT_AD_INLINE constexpr Taylor& operator+=(const Taylor& b) {
    for (int k = 0; k <= K; ++k) c_[k] += b.c_[k];
    return *this;
  }
  CTRLKIT_AD_INLINE constexpr Taylor& operator-=(const Taylor& b) {
    for (int k = 0; k <= K; ++k) c_[k] -= b.c_[k];
    return *this;
  }
  CTRLKIT_AD_INLINE constexpr Taylor& operator*=(const Taylor& b) {
    // Descending k: c_k only reads a_j with j <= k, which are still the old values.
    for (int k = K; k >= 0; --k) {
      T s = c_[k] * b.c_[0];
      for (int j = 0; j < k; ++j) s += c_[j] * b.c_[k - j];
      c_[k] = s;
    }
    return *this;
  }
  CTRLKIT_AD_INLINE constexpr Taylor& operator/=(const Taylor& b) {
    // c = a / b  <=>  c b = a:  c_k = (a_k - sum_{j<k} c_j b_{k-j}) / b_0.
    const T inv = T(1) / b.c_[0];
    for (int k = 0; k <= K; ++k) {
      T s = c_[k];
      for (int j = 0; j < k; ++j) s -= c_[j] * b.c_[k - j];
      c_[k] = s * inv;
    }
    return *this;
  }
  template <class C>
  requires TaylorConstant<C, T> CTRLKIT_AD_INLINE constexpr Taylor& operator+=(const C& a) {
    c_[0] += T(a);
    return *this;
  }
  template <class C>
  requires TaylorConstant<C, T> CTRLKIT_AD_INLINE constexpr Taylor& operator-=(const C& a) {
    c_[0] -= T(a);
    return *this;
  }
  template <class C>
  requires TaylorConstant<C, T> CTRLKIT_AD_INLINE constexpr Taylor& operator*=(const C& a) {
    const T s(a);
    for (auto& c : c_) c *= s;
    return *this;
  }
  template <class C>
  requires TaylorConstant<C, T> CTRLKIT_AD_INLINE constexpr Taylor& operator/=(const C& a) {
    return *this *= T(T(1) / T(a));
  }

 private:
  std::array<T, K + 1> c_;
};

// ---- arithmetic -------------------------------------------------------------------------------

/// Arithmetic between Taylor polynomials, and with a constant (`T` or an arithmetic type).
///@{
template <class T, int K>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Taylor<T, K> operator+(const Taylor<T, K>& a) {
  return a;
}
template <class T, int K>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Taylor<T, K> operator-(const Taylor<T, K>& a) {
  Taylor<T, K> r;
  for (int k = 0; k <= K; ++k) r[k] = -a[k];
  return r;
}
template <class T, int K>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Taylor<T, K> operator+(Taylor<T, K> a, const Taylor<T, K>& b) {
  return a += b;
}
template <class T, int K>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Taylor<T, K> operator-(Taylor<T, K> a, const Taylor<T, K>& b) {
  return a -= b;
}
template <class T, int K>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Taylor<T, K> operator*(Taylor<T, K> a, const Taylor<T, K>& b) {
  return a *= b;
}
template <class T, int K>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Taylor<T, K> operator/(Taylor<T, K> a, const Taylor<T, K>& b) {
  return a /= b;
}

template <class T, int K, class C>
requires TaylorConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Taylor<T, K> operator+(Taylor<T, K> a, const C& c) {
  return a += c;
}
template <class T, int K, class C>
requires TaylorConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Taylor<T, K> operator+(const C& c, Taylor<T, K> a) {
  return a += c;
}
template <class T, int K, class C>
requires TaylorConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Taylor<T, K> operator-(Taylor<T, K> a, const C& c) {
  return a -= c;
}
template <class T, int K, class C>
requires TaylorConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Taylor<T, K> operator-(const C& c, const Taylor<T, K>& a) {
  return -a + c;
}
template <class T, int K, class C>
requires TaylorConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Taylor<T, K> operator*(Taylor<T, K> a, const C& c) {
  return a *= c;
}
template <class T, int K, class C>
requires TaylorConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Taylor<T, K> operator*(const C& c, Taylor<T, K> a) {
  return a *= c;
}
template <class T, int K, class C>
requires TaylorConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Taylor<T, K> operator/(Taylor<T, K> a, const C& c) {
  return a /= c;
}
template <class T, int K, class C>
requires TaylorConstant<C, T>
[[nodiscard]] CTRLKIT_AD_INLINE constexpr Taylor<T, K> operator/(const C& c, const Taylor<T, K>& a) {
  return Taylor<T, K>(c) /= a;
}

///@}

/// Comparisons look at the values a_0 only (pivoting and branches in generic code).
///@{
template <class T, int K>
[[nodiscard]] constexpr bool operator==(const Taylor<T, K>& a, const Taylor<T, K>& b) {
  return a[0] == b[0];
}
template <class T, int K>
[[nodiscard]] constexpr auto operator<=>(const Taylor<T, K>& a, const Taylor<T, K>& b) {
  return a[0] <=> b[0];
}
template <class T, int K, class C>
requires TaylorConstant<C, T>
[[nodiscard]] constexpr bool operator==(const Taylor<T, K>& a, const C& c) { return a[0] == T(c); }
template <class T, int K, class C>
requires TaylorConstant<C, T>
[[nodiscard]] constexpr auto operator<=>(const Taylor<T, K>& a, const C& c) { return a[0] <=> T(c); }

///@}

/// Prints the coefficients as `{a_0, a_1, ..., a_K}`.
template <class T, int K>
std::ostream& operator<<(std::ostream& os, const Taylor<T, K>& a) {
  os << "{";
  for (int k = 0; k <= K; ++k) os << (k ? ", " : "") << a[k];
  return os << "}";
}

// ---- value access -----------------------------------------------------------------------------

/// The value of a Taylor polynomial, one level down: `value(Taylor<T, K>) -> T` (the coefficient a_0).
template <class T, int K>
[[nodiscard]] constexpr const T& value(const Taylor<T, K>& a) {
  return a[0];
}
/// The innermost `double` of a (possibly nested) Taylor polynomial's value.
template <class T, int K>
[[nodiscard]] constexpr double scalar_value(const Taylor<T, K>& a) {
  return scalar_value(a[0]);
}

namespace detail {

/// Coefficients of c = F(a) from c' = a' w, i.e. c_k = (1/k) sum_{j=1..k} j a_j w_{k-j}, where w is
/// known up to degree k-1 when c_k is needed; `next_w(c, w, k)` fills w_k once c_0..c_k are known.
template <class T, int K, class NextW>
constexpr void taylor_ode(const Taylor<T, K>& a, Taylor<T, K>& c, Taylor<T, K>& w, NextW next_w) {
  next_w(c, w, 0);
  for (int k = 1; k <= K; ++k) {
    T s = a[1] * w[k - 1];
    for (int j = 2; j <= k; ++j) s += double(j) * a[j] * w[k - j];
    c[k] = s / double(k);
    next_w(c, w, k);
  }
}

/// c = F(a) from w c' = a' (so F' = 1/w): c_k = (k a_k - sum_{j=1..k-1} j c_j w_{k-j}) / (k w_0).
template <class T, int K>
constexpr void taylor_inverse_ode(const Taylor<T, K>& a, const Taylor<T, K>& w, Taylor<T, K>& c) {
  if constexpr (K >= 1) {
    const T inv_w0 = T(1) / w[0];
    for (int k = 1; k <= K; ++k) {
      T s = double(k) * a[k];
      for (int j = 1; j < k; ++j) s -= double(j) * c[j] * w[k - j];
      c[k] = s * inv_w0 / double(k);
    }
  }
}

/// Paired sine/cosine (or sinh/cosh when `hyperbolic`): s' = a' c, c' = -+ a' s.
template <bool Hyperbolic, class T, int K>
constexpr void taylor_sincos(const Taylor<T, K>& a, Taylor<T, K>& s, Taylor<T, K>& c) {
  using std::cosh, std::sinh;
  if constexpr (Hyperbolic) {
    s[0] = T(sinh(a[0]));
    c[0] = T(cosh(a[0]));
  } else {
    sin_cos(a[0], s[0], c[0]);  // one fused pair per nesting level for dual coefficients
  }
  for (int k = 1; k <= K; ++k) {
    T ss = a[1] * c[k - 1];
    T cc = a[1] * s[k - 1];
    for (int j = 2; j <= k; ++j) {
      ss += double(j) * a[j] * c[k - j];
      cc += double(j) * a[j] * s[k - j];
    }
    s[k] = ss / double(k);
    c[k] = Hyperbolic ? T(cc / double(k)) : T(-cc / double(k));
  }
}

/// sin(a) and cos(a) of a Taylor polynomial together, from one paired recurrence (the overload of
/// dual.hpp's `sin_cos` that fused callers such as the biped's kinematics pick for Taylor scalars).
template <class T, int K>
constexpr void sin_cos(const Taylor<T, K>& a, Taylor<T, K>& s, Taylor<T, K>& c) {
  taylor_sincos<false>(a, s, c);
}

}  // namespace detail

// ---- elementary functions (found by ADL) -------------------------------------------------------

/// exp(a): c' = a' c.
template <class T, int K>
[[nodiscard]] Taylor<T, K> exp(const Taylor<T, K>& a) {
  using std::exp;
  Taylor<T, K> c;
  c[0] = T(exp(a[0]));
  for (int k = 1; k <= K; ++k) {
    T s = a[1] * c[k - 1];
    for (int j = 2; j <= k; ++j) s += double(j) * a[j] * c[k - j];
    c[k] = s / double(k);
  }
  return c;
}
/// log(a) for a_0 > 0: a c' = a'.
template <class T, int K>
[[nodiscard]] Taylor<T, K> log(const Taylor<T, K>& a) {
  using std::log;
  Taylor<T, K> c;
  c[0] = T(log(a[0]));
  detail::taylor_inverse_ode(a, a, c);
  return c;
}
/// sqrt(a) for a_0 > 0: c^2 = a, c_k = (a_k - sum_{j=1..k-1} c_j c_{k-j}) / (2 c_0).
template <class T, int K>
[[nodiscard]] Taylor<T, K> sqrt(const Taylor<T, K>& a) {
  using std::sqrt;
  Taylor<T, K> c;
  c[0] = T(sqrt(a[0]));
  if constexpr (K >= 1) {
    const T inv = T(0.5) / c[0];
    for (int k = 1; k <= K; ++k) {
      T s = a[k];
      for (int j = 1; j < k; ++j) s -= c[j] * c[k - j];
      c[k] = s * inv;
    }
  }
  return c;
}
/// sin(a), cos(a), sinh(a), cosh(a) from the paired recurrences s' = a' c, c' = -+ a' s.
///@{
template <class T, int K>
[[nodiscard]] Taylor<T, K> sin(const Taylor<T, K>& a) {
  Taylor<T, K> s, c;
  detail::taylor_sincos<false>(a, s, c);
  return s;
}
template <class T, int K>
[[nodiscard]] Taylor<T, K> cos(const Taylor<T, K>& a) {
  Taylor<T, K> s, c;
  detail::taylor_sincos<false>(a, s, c);
  return c;
}
template <class T, int K>
[[nodiscard]] Taylor<T, K> sinh(const Taylor<T, K>& a) {
  Taylor<T, K> s, c;
  detail::taylor_sincos<true>(a, s, c);
  return s;
}
template <class T, int K>
[[nodiscard]] Taylor<T, K> cosh(const Taylor<T, K>& a) {
  Taylor<T, K> s, c;
  detail::taylor_sincos<true>(a, s, c);
  return c;
}
///@}
/// tan(a): c' = a' (1 + c^2).
template <class T, int K>
[[nodiscard]] Taylor<T, K> tan(const Taylor<T, K>& a) {
  using std::tan;
  Taylor<T, K> c, w;
  c[0] = T(tan(a[0]));
  detail::taylor_ode(a, c, w, [](const Taylor<T, K>& cc, Taylor<T, K>& ww, int k) {
    T s = cc[0] * cc[k];
    for (int j = 1; j <= k; ++j) s += cc[j] * cc[k - j];
    ww[k] = k == 0 ? T(1 + s) : s;
  });
  return c;
}
/// tanh(a): c' = a' (1 - c^2).
template <class T, int K>
[[nodiscard]] Taylor<T, K> tanh(const Taylor<T, K>& a) {
  using std::tanh;
  Taylor<T, K> c, w;
  c[0] = T(tanh(a[0]));
  detail::taylor_ode(a, c, w, [](const Taylor<T, K>& cc, Taylor<T, K>& ww, int k) {
    T s = cc[0] * cc[k];
    for (int j = 1; j <= k; ++j) s += cc[j] * cc[k - j];
    ww[k] = k == 0 ? T(1 - s) : T(-s);
  });
  return c;
}
/// atan(a): (1 + a^2) c' = a'.
template <class T, int K>
[[nodiscard]] Taylor<T, K> atan(const Taylor<T, K>& a) {
  using std::atan;
  Taylor<T, K> c;
  c[0] = T(atan(a[0]));
  detail::taylor_inverse_ode(a, Taylor<T, K>(1.0) + a * a, c);
  return c;
}
/// asin(a) for |a_0| < 1: sqrt(1 - a^2) c' = a'.
template <class T, int K>
[[nodiscard]] Taylor<T, K> asin(const Taylor<T, K>& a) {
  using std::asin;
  Taylor<T, K> c;
  c[0] = T(asin(a[0]));
  detail::taylor_inverse_ode(a, sqrt(Taylor<T, K>(1.0) - a * a), c);
  return c;
}
/// acos(a) = pi/2 - asin(a) for |a_0| < 1.
template <class T, int K>
[[nodiscard]] Taylor<T, K> acos(const Taylor<T, K>& a) {
  using std::acos;
  Taylor<T, K> c = -asin(a);
  c[0] = T(acos(a[0]));
  return c;
}
/// atan2(y, x), the angle of (x, y), for (x_0, y_0) != 0: (x^2 + y^2) c' = x y' - y x'.
template <class T, int K>
[[nodiscard]] Taylor<T, K> atan2(const Taylor<T, K>& y, const Taylor<T, K>& x) {
  using std::atan2;
  Taylor<T, K> c;
  c[0] = T(atan2(y[0], x[0]));
  if constexpr (K >= 1) {
    const Taylor<T, K> w = x * x + y * y;
    const T inv_w0 = T(1) / w[0];
    for (int k = 1; k <= K; ++k) {
      // coefficient of t^(k-1) in x y' - y x'
      T s(0);
      for (int i = 0; i < k; ++i) s += double(k - i) * (x[i] * y[k - i] - y[i] * x[k - i]);
      for (int j = 1; j < k; ++j) s -= double(j) * c[j] * w[k - j];
      c[k] = s * inv_w0 / double(k);
    }
  }
  return c;
}
/// atan2 with one constant argument.
///@{
template <class T, int K, class C>
requires TaylorConstant<C, T>
[[nodiscard]] Taylor<T, K> atan2(const Taylor<T, K>& y, const C& x) { return atan2(y, Taylor<T, K>(x)); }
template <class T, int K, class C>
requires TaylorConstant<C, T>
[[nodiscard]] Taylor<T, K> atan2(const C& y, const Taylor<T, K>& x) { return atan2(Taylor<T, K>(y), x); }
///@}
/// |a| = sign(a_0) a; at a_0 = 0 the positive branch is taken (the function is not smooth there).
template <class T, int K>
[[nodiscard]] Taylor<T, K> abs(const Taylor<T, K>& a) {
  return a[0] < T(0) ? -a : a;
}
/// a^2.
template <class T, int K>
[[nodiscard]] Taylor<T, K> abs2(const Taylor<T, K>& a) {
  return a * a;
}
/// a^p for a constant exponent. A non-negative integer p (an arithmetic constant) is evaluated by
/// repeated multiplication, so a_0 = 0 is allowed; otherwise a_0 > 0 and a c' = p a' c is used.
template <class T, int K, class C>
requires TaylorConstant<C, T>
[[nodiscard]] Taylor<T, K> pow(const Taylor<T, K>& a, const C& p) {
  using std::pow;
  if constexpr (std::is_arithmetic_v<C>) {
    const double pd = static_cast<double>(p);
    if (pd >= 0 && pd <= 64 && pd == static_cast<double>(static_cast<int>(pd))) {
      Taylor<T, K> r(1.0), base = a;
      for (int e = static_cast<int>(pd); e > 0; e >>= 1) {
        if (e & 1) r *= base;
        if (e > 1) base *= base;
      }
      return r;
    }
  }
  const T pp(p);
  Taylor<T, K> c;
  c[0] = T(pow(a[0], pp));
  if constexpr (K >= 1) {
    const T inv_a0 = T(1) / a[0];
    for (int k = 1; k <= K; ++k) {
      // k a_0 c_k = sum_{j=1..k} (p j - (k - j)) a_j c_{k-j}
      T s(0);
      for (int j = 1; j <= k; ++j) s += (pp * double(j) - double(k - j)) * a[j] * c[k - j];
      c[k] = s * inv_a0 / double(k);
    }
  }
  return c;
}
/// a^b = exp(b log a), for a_0 > 0.
template <class T, int K>
[[nodiscard]] Taylor<T, K> pow(const Taylor<T, K>& a, const Taylor<T, K>& b) {
  return exp(b * log(a));
}
/// c^b = exp(b log c), for c > 0.
template <class T, int K, class C>
requires TaylorConstant<C, T>
[[nodiscard]] Taylor<T, K> pow(const C& c, const Taylor<T, K>& b) {
  using std::log;
  return exp(b * T(log(T(c))));
}
/// True when every coefficient is finite.
template <class T, int K>
[[nodiscard]] bool isfinite(const Taylor<T, K>& a) {
  using std::isfinite;
  for (int k = 0; k <= K; ++k)
    if (!isfinite(a[k])) return false;
  return true;
}
/// NaN / infinity tests of the value a_0.
///@{
template <class T, int K>
[[nodiscard]] bool isnan(const Taylor<T, K>& a) {
  using std::isnan;
  return isnan(a[0]);
}
template <class T, int K>
[[nodiscard]] bool isinf(const Taylor<T, K>& a) {
  using std::isinf;
  return isinf(a[0]);
}
///@}

/// Real-scalar helpers for Eigen's generic code: conj(a) = real(a) = a, imag(a) = 0.
///@{
template <class T, int K>
[[nodiscard]] constexpr const Taylor<T, K>& conj(const Taylor<T, K>& a) {
  return a;
}
template <class T, int K>
[[nodiscard]] constexpr const Taylor<T, K>& real(const Taylor<T, K>& a) {
  return a;
}
template <class T, int K>
[[nodiscard]] constexpr Taylor<T, K> imag(const Taylor<T, K>&) {
  return Taylor<T, K>(0.0);
}

}  // namespace ctrlkit::ad

namespace Eigen {

/// Eigen traits of a Taylor polynomial: (K+1) T's to read and add, (K+1)(K+2)/2 to multiply.
template <class T, int K>
struct NumTraits<ctrlkit::ad::Taylor<T, K>>
    : ctrlkit::ad::detail::AdNumTraits<ctrlkit::ad::Taylor<T, K>, T, K + 1, (K + 1) * (K + 2) / 2> {};

/// `Matrix<Taylor<T, K>> op Matrix<T>` and the reverse yield Taylor polynomials.
template <class T, int K, typename BinaryOp>
struct ScalarBinaryOpTraits<ctrlkit::ad::Taylor<T, K>, T, BinaryOp> {
  using ReturnType = ctrlkit::ad::Taylor<T, K>;
};
template <class T, int K, typename BinaryOp>
struct ScalarBinaryOpTraits<T, ctrlkit::ad::Taylor<T, K>, BinaryOp> {
  using ReturnType = ctrlkit::ad::Taylor<T, K>;
};

}  // namespace Eigen
