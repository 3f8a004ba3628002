// Eager forward-mode dual numbers: a value and N directional derivatives, every operation
// evaluated at once (no expression templates), for Jacobians by one pass over N directions.
//
// Dual<N> is a drop-in scalar for the model templates (include/cotrans/model/*.hpp) and for
// Eigen: it has the member API of Eigen::AutoDiffScalar the code uses (value(), derivatives()),
// Eigen::NumTraits and Eigen::ScalarBinaryOpTraits with double both ways, std::numeric_limits,
// and the elementary functions found by argument-dependent lookup (sqrt, sin, cos, tan, asin,
// acos, atan, atan2, exp, log, pow, abs, abs2, min, max, ...). Comparisons compare values.
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Core>

namespace cotrans {

#if defined(__GNUC__)
#define COTRANS_DUAL_INLINE __attribute__((always_inline)) inline
#else
#define COTRANS_DUAL_INLINE inline
#endif

/// Value and N partial derivatives. Default construction leaves both uninitialized (as for
/// double), so the inline storage of Eigen matrices of Dual costs nothing to create.
template <int N>
class Dual {
 public:
  static_assert(N > 0, "Dual: at least one direction");
  /// Derivative vector (fixed size, vectorized by Eigen where its size allows).
  using Der = Eigen::Matrix<double, N, 1>;
  using Real = double;
  static constexpr int kDirections = N;

  Dual() = default;
  /// A constant: value x, every derivative zero (implicit, like double -> AutoDiffScalar).
  COTRANS_DUAL_INLINE Dual(double x) : v_(x) {  // NOLINT(runtime/explicit)
    for (int i = 0; i < N; ++i) d_[i] = 0.0;
  }
  template <class E>
  COTRANS_DUAL_INLINE Dual(double x, const Eigen::MatrixBase<E>& d) : v_(x) {
    derivatives() = d;
  }
  /// The independent variable x in direction k (derivative e_k).
  COTRANS_DUAL_INLINE static Dual variable(double x, int k) {
    Dual r(x);
    r.d_[k] = 1.0;
    return r;
  }

  /// Value x with derivatives left uninitialized (filled by the caller).
  struct Uninit {};
  COTRANS_DUAL_INLINE Dual(double x, Uninit) : v_(x) {}

  COTRANS_DUAL_INLINE double* der() { return d_; }
  COTRANS_DUAL_INLINE const double* der() const { return d_; }

  COTRANS_DUAL_INLINE double& value() { return v_; }
  COTRANS_DUAL_INLINE const double& value() const { return v_; }
  /// The derivatives as an Eigen vector (a view of the storage).
  COTRANS_DUAL_INLINE Eigen::Map<Der> derivatives() { return Eigen::Map<Der>(d_); }
  COTRANS_DUAL_INLINE Eigen::Map<const Der> derivatives() const {
    return Eigen::Map<const Der>(d_);
  }

  // the derivative loops are plain loops on the storage, which the compiler vectorizes inline
  // (Eigen's fixed-size expressions on d_ end up as out-of-line calls inside the large model
  // functions)
  COTRANS_DUAL_INLINE Dual& operator+=(const Dual& b) {
    v_ += b.v_;
    for (int i = 0; i < N; ++i) der()[i] += b.der()[i];
    return *this;
  }
  COTRANS_DUAL_INLINE Dual& operator-=(const Dual& b) {
    v_ -= b.v_;
    for (int i = 0; i < N; ++i) der()[i] -= b.der()[i];
    return *this;
  }
  COTRANS_DUAL_INLINE Dual& operator*=(const Dual& b) {
    const double av = v_, bv = b.v_;
    for (int i = 0; i < N; ++i) der()[i] = der()[i] * bv + b.der()[i] * av;
    v_ = av * bv;
    return *this;
  }
  COTRANS_DUAL_INLINE Dual& operator/=(const Dual& b) {
    const double inv = 1.0 / b.v_;
    const double q = v_ * inv;
    for (int i = 0; i < N; ++i) der()[i] = (der()[i] - b.der()[i] * q) * inv;
    v_ = q;
    return *this;
  }
  COTRANS_DUAL_INLINE Dual& operator+=(double b) {
    v_ += b;
    return *this;
  }
  COTRANS_DUAL_INLINE Dual& operator-=(double b) {
    v_ -= b;
    return *this;
  }
  COTRANS_DUAL_INLINE Dual& operator*=(double b) {
    v_ *= b;
    for (int i = 0; i < N; ++i) der()[i] *= b;
    return *this;
  }
  COTRANS_DUAL_INLINE Dual& operator/=(double b) {
    const double inv = 1.0 / b;
    v_ *= inv;
    for (int i = 0; i < N; ++i) der()[i] *= inv;
    return *this;
  }

 private:
  // a plain array, not an Eigen vector: copies of Dual stay trivial and inline (an Eigen member
  // made every copy an out-of-line assignment call, 37% of a Jacobian's time)
  alignas(16) double d_[N];
  double v_;
};

// ---- arithmetic ----

/// r = sa a.d + sb b.d (the derivative of most binary operations).
template <int N>
COTRANS_DUAL_INLINE Dual<N> combine(double v, const Dual<N>& a, double sa, const Dual<N>& b,
                                    double sb) {
  Dual<N> r(v, typename Dual<N>::Uninit{});
  for (int i = 0; i < N; ++i) r.der()[i] = a.der()[i] * sa + b.der()[i] * sb;
  return r;
}
/// r = s a.d.
template <int N>
COTRANS_DUAL_INLINE Dual<N> scaled(double v, const Dual<N>& a, double s) {
  Dual<N> r(v, typename Dual<N>::Uninit{});
  for (int i = 0; i < N; ++i) r.der()[i] = a.der()[i] * s;
  return r;
}

template <int N>
COTRANS_DUAL_INLINE Dual<N> operator+(const Dual<N>& a) {
  return a;
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> operator-(const Dual<N>& a) {
  Dual<N> r(-a.value(), typename Dual<N>::Uninit{});
  for (int i = 0; i < N; ++i) r.der()[i] = -a.der()[i];
  return r;
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> operator+(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.value() + b.value(), typename Dual<N>::Uninit{});
  for (int i = 0; i < N; ++i) r.der()[i] = a.der()[i] + b.der()[i];
  return r;
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> operator+(const Dual<N>& a, double b) {
  Dual<N> r = a;
  r.value() += b;
  return r;
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> operator+(double a, const Dual<N>& b) {
  Dual<N> r = b;
  r.value() += a;
  return r;
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> operator-(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.value() - b.value(), typename Dual<N>::Uninit{});
  for (int i = 0; i < N; ++i) r.der()[i] = a.der()[i] - b.der()[i];
  return r;
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> operator-(const Dual<N>& a, double b) {
  Dual<N> r = a;
  r.value() -= b;
  return r;
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> operator-(double a, const Dual<N>& b) {
  Dual<N> r = -b;
  r.value() += a;
  return r;
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> operator*(const Dual<N>& a, const Dual<N>& b) {
  return combine(a.value() * b.value(), a, b.value(), b, a.value());
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> operator*(const Dual<N>& a, double b) {
  return scaled(a.value() * b, a, b);
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> operator*(double a, const Dual<N>& b) {
  return scaled(a * b.value(), b, a);
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> operator/(const Dual<N>& a, const Dual<N>& b) {
  const double inv = 1.0 / b.value();
  const double q = a.value() * inv;
  return combine(q, a, inv, b, -q * inv);
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> operator/(const Dual<N>& a, double b) {
  const double inv = 1.0 / b;
  return scaled(a.value() * inv, a, inv);
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> operator/(double a, const Dual<N>& b) {
  const double inv = 1.0 / b.value();
  const double q = a * inv;
  return scaled(q, b, -q * inv);
}

// ---- comparisons (on the value) ----

#define COTRANS_DUAL_COMPARISON(OP)                                          \
  template <int N>                                                           \
  COTRANS_DUAL_INLINE bool operator OP(const Dual<N>& a, const Dual<N>& b) { \
    return a.value() OP b.value();                                           \
  }                                                                          \
  template <int N>                                                           \
  COTRANS_DUAL_INLINE bool operator OP(const Dual<N>& a, double b) {         \
    return a.value() OP b;                                                   \
  }                                                                          \
  template <int N>                                                           \
  COTRANS_DUAL_INLINE bool operator OP(double a, const Dual<N>& b) {         \
    return a OP b.value();                                                   \
  }
COTRANS_DUAL_COMPARISON(==)
COTRANS_DUAL_COMPARISON(!=)
COTRANS_DUAL_COMPARISON(<)
COTRANS_DUAL_COMPARISON(<=)
COTRANS_DUAL_COMPARISON(>)
COTRANS_DUAL_COMPARISON(>=)
#undef COTRANS_DUAL_COMPARISON

// ---- elementary functions: f(a) = f(a.v) + f'(a.v) a.d ----

/// f(a) with value fa and derivative dfa = f'(a.value()).
template <int N>
COTRANS_DUAL_INLINE Dual<N> chain(const Dual<N>& a, double fa, double dfa) {
  return scaled(fa, a, dfa);
}

template <int N>
COTRANS_DUAL_INLINE Dual<N> sqrt(const Dual<N>& a) {
  const double s = std::sqrt(a.value());
  return chain(a, s, 0.5 / s);
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> sin(const Dual<N>& a) {
  return chain(a, std::sin(a.value()), std::cos(a.value()));
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> cos(const Dual<N>& a) {
  return chain(a, std::cos(a.value()), -std::sin(a.value()));
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> tan(const Dual<N>& a) {
  const double t = std::tan(a.value());
  return chain(a, t, 1.0 + t * t);
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> asin(const Dual<N>& a) {
  return chain(a, std::asin(a.value()), 1.0 / std::sqrt(1.0 - a.value() * a.value()));
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> acos(const Dual<N>& a) {
  return chain(a, std::acos(a.value()), -1.0 / std::sqrt(1.0 - a.value() * a.value()));
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> atan(const Dual<N>& a) {
  return chain(a, std::atan(a.value()), 1.0 / (1.0 + a.value() * a.value()));
}
/// atan2(y, x): d = (x dy - y dx) / (x^2 + y^2).
template <int N>
COTRANS_DUAL_INLINE Dual<N> atan2(const Dual<N>& y, const Dual<N>& x) {
  const double inv = 1.0 / (x.value() * x.value() + y.value() * y.value());
  return combine(std::atan2(y.value(), x.value()), y, x.value() * inv, x, -y.value() * inv);
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> atan2(const Dual<N>& y, double x) {
  const double inv = 1.0 / (x * x + y.value() * y.value());
  return chain(y, std::atan2(y.value(), x), x * inv);
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> atan2(double y, const Dual<N>& x) {
  const double inv = 1.0 / (x.value() * x.value() + y * y);
  return chain(x, std::atan2(y, x.value()), -y * inv);
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> exp(const Dual<N>& a) {
  const double e = std::exp(a.value());
  return chain(a, e, e);
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> log(const Dual<N>& a) {
  return chain(a, std::log(a.value()), 1.0 / a.value());
}
/// a^p for a constant exponent p.
template <int N>
COTRANS_DUAL_INLINE Dual<N> pow(const Dual<N>& a, double p) {
  const double ap = std::pow(a.value(), p);
  return chain(a, ap, p * std::pow(a.value(), p - 1.0));
}
/// a^b = exp(b log a) (a > 0).
template <int N>
COTRANS_DUAL_INLINE Dual<N> pow(const Dual<N>& a, const Dual<N>& b) {
  const double la = std::log(a.value());
  const double ab = std::pow(a.value(), b.value());
  return combine(ab, a, b.value() * ab / a.value(), b, ab * la);
}
/// |a|; the derivative of the positive branch at 0.
template <int N>
COTRANS_DUAL_INLINE Dual<N> abs(const Dual<N>& a) {
  return a.value() < 0.0 ? -a : a;
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> abs2(const Dual<N>& a) {
  return chain(a, a.value() * a.value(), 2.0 * a.value());
}
/// The smaller argument (the first one on ties), with its derivatives.
template <int N>
COTRANS_DUAL_INLINE Dual<N> min(const Dual<N>& a, const Dual<N>& b) {
  return b.value() < a.value() ? b : a;
}
/// The larger argument (the first one on ties), with its derivatives.
template <int N>
COTRANS_DUAL_INLINE Dual<N> max(const Dual<N>& a, const Dual<N>& b) {
  return a.value() < b.value() ? b : a;
}
template <int N>
COTRANS_DUAL_INLINE const Dual<N>& real(const Dual<N>& a) {
  return a;
}
template <int N>
COTRANS_DUAL_INLINE Dual<N> imag(const Dual<N>&) {
  return Dual<N>(0.0);
}
template <int N>
COTRANS_DUAL_INLINE const Dual<N>& conj(const Dual<N>& a) {
  return a;
}
template <int N>
COTRANS_DUAL_INLINE bool isfinite(const Dual<N>& a) {
  return std::isfinite(a.value()) && a.derivatives().allFinite();
}
template <int N>
COTRANS_DUAL_INLINE bool isnan(const Dual<N>& a) {
  return std::isnan(a.value());
}
template <int N>
COTRANS_DUAL_INLINE bool isinf(const Dual<N>& a) {
  return std::isinf(a.value());
}

/// Value part of a scalar (see types.hpp).
template <int N>
COTRANS_DUAL_INLINE double value(const Dual<N>& x) {
  return x.value();
}

// Seeding a pass of Dual<N>: seedPass<N> (common/math.hpp).

}  // namespace cotrans

namespace Eigen {

template <int N>
struct NumTraits<cotrans::Dual<N>> : NumTraits<double> {
  using Real = cotrans::Dual<N>;
  using NonInteger = cotrans::Dual<N>;
  using Nested = cotrans::Dual<N>;
  using Literal = double;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    // trivially copyable, and its default constructor does nothing (as for double)
    RequireInitialization = 0,
    ReadCost = N + 1,
    AddCost = N + 1,
    MulCost = 2 * N + 1
  };
};

template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<cotrans::Dual<N>, double, BinaryOp> {
  using ReturnType = cotrans::Dual<N>;
};
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<double, cotrans::Dual<N>, BinaryOp> {
  using ReturnType = cotrans::Dual<N>;
};

}  // namespace Eigen

namespace std {
template <int N>
struct numeric_limits<cotrans::Dual<N>> : numeric_limits<double> {};
}  // namespace std
