// Forward-mode automatic differentiation for the kernel's element functions.
//
// Every element (joint residual, spring energy, contact law) is written once as a
// template over its scalar type S. With S = double it is evaluated; with
// S = Dual<double, N> it yields the gradient in its N local coordinates; with
// S = Dual<Dual<double, N>, N> (forward over forward) it yields the Hessian too.
// N is small (3 per body the element touches, at most 9), so the derivative parts are
// fixed-size arrays on the stack: no heap traffic in solver loops.
#pragma once

#include <array>
#include <cmath>

namespace orthograsp {

template <class T, int N>
struct Dual {
  T v{};                 // value
  std::array<T, N> d{};  // partial derivatives

  Dual() = default;
  Dual(double c) : v(c) {}  // NOLINT: constants convert implicitly
  static Dual variable(const T& value, int i) {
    Dual x;
    x.v = value;
    x.d[i] = T(1.0);
    return x;
  }
};

// value() strips all derivative layers.
inline double value(double x) { return x; }
template <class T, int N>
double value(const Dual<T, N>& x) {
  return value(x.v);
}

// ---- arithmetic -------------------------------------------------------------
template <class T, int N>
Dual<T, N> operator+(const Dual<T, N>& a, const Dual<T, N>& b) {
  Dual<T, N> r;
  r.v = a.v + b.v;
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] + b.d[i];
  return r;
}
template <class T, int N>
Dual<T, N> operator-(const Dual<T, N>& a, const Dual<T, N>& b) {
  Dual<T, N> r;
  r.v = a.v - b.v;
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] - b.d[i];
  return r;
}
template <class T, int N>
Dual<T, N> operator-(const Dual<T, N>& a) {
  Dual<T, N> r;
  r.v = -a.v;
  for (int i = 0; i < N; ++i) r.d[i] = -a.d[i];
  return r;
}
template <class T, int N>
Dual<T, N> operator*(const Dual<T, N>& a, const Dual<T, N>& b) {
  Dual<T, N> r;
  r.v = a.v * b.v;
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] * b.v + a.v * b.d[i];
  return r;
}
template <class T, int N>
Dual<T, N> operator/(const Dual<T, N>& a, const Dual<T, N>& b) {
  Dual<T, N> r;
  r.v = a.v / b.v;
  const T inv = T(1.0) / b.v;
  for (int i = 0; i < N; ++i) r.d[i] = (a.d[i] - r.v * b.d[i]) * inv;
  return r;
}
// mixed with plain constants
template <class T, int N>
Dual<T, N> operator+(const Dual<T, N>& a, double b) {
  Dual<T, N> r = a;
  r.v = r.v + b;
  return r;
}
template <class T, int N>
Dual<T, N> operator+(double a, const Dual<T, N>& b) {
  return b + a;
}
template <class T, int N>
Dual<T, N> operator-(const Dual<T, N>& a, double b) {
  Dual<T, N> r = a;
  r.v = r.v - b;
  return r;
}
template <class T, int N>
Dual<T, N> operator-(double a, const Dual<T, N>& b) {
  return -(b - a);
}
template <class T, int N>
Dual<T, N> operator*(const Dual<T, N>& a, double b) {
  Dual<T, N> r;
  r.v = a.v * b;
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] * b;
  return r;
}
template <class T, int N>
Dual<T, N> operator*(double a, const Dual<T, N>& b) {
  return b * a;
}
template <class T, int N>
Dual<T, N> operator/(const Dual<T, N>& a, double b) {
  return a * (1.0 / b);
}
template <class T, int N>
Dual<T, N> operator/(double a, const Dual<T, N>& b) {
  return Dual<T, N>(a) / b;
}
template <class T, int N>
Dual<T, N>& operator+=(Dual<T, N>& a, const Dual<T, N>& b) {
  return a = a + b;
}
template <class T, int N>
Dual<T, N>& operator-=(Dual<T, N>& a, const Dual<T, N>& b) {
  return a = a - b;
}
template <class T, int N>
Dual<T, N>& operator*=(Dual<T, N>& a, const Dual<T, N>& b) {
  return a = a * b;
}

// comparisons act on the value only (branches are chosen by value, as in the paper's Eq 6)
template <class T, int N>
bool operator<(const Dual<T, N>& a, double b) { return value(a) < b; }
template <class T, int N>
bool operator>(const Dual<T, N>& a, double b) { return value(a) > b; }
template <class T, int N>
bool operator<=(const Dual<T, N>& a, double b) { return value(a) <= b; }
template <class T, int N>
bool operator>=(const Dual<T, N>& a, double b) { return value(a) >= b; }

// ---- elementary functions: chain rule on the outer layer, recursion on the inner ----
// A unary function g with derivative g' maps (v, d) to (g(v), g'(v) d).
template <class T, int N>
Dual<T, N> chain(const Dual<T, N>& a, const T& g, const T& dg) {
  Dual<T, N> r;
  r.v = g;
  for (int i = 0; i < N; ++i) r.d[i] = dg * a.d[i];
  return r;
}

using std::cos;
using std::exp;
using std::log;
using std::pow;
using std::sin;
using std::sqrt;

template <class T, int N>
Dual<T, N> sqrt(const Dual<T, N>& a) {
  const T s = sqrt(a.v);
  return chain(a, s, T(0.5) / s);
}
template <class T, int N>
Dual<T, N> sin(const Dual<T, N>& a) {
  return chain(a, sin(a.v), cos(a.v));
}
template <class T, int N>
Dual<T, N> cos(const Dual<T, N>& a) {
  return chain(a, cos(a.v), -sin(a.v));
}
template <class T, int N>
Dual<T, N> exp(const Dual<T, N>& a) {
  const T e = exp(a.v);
  return chain(a, e, e);
}
template <class T, int N>
Dual<T, N> log(const Dual<T, N>& a) {
  return chain(a, log(a.v), T(1.0) / a.v);
}
// x^p for a constant exponent p; callers guarantee x > 0 where p < 2 (indentation > 0).
template <class T, int N>
Dual<T, N> pow(const Dual<T, N>& a, double p) {
  const T xp1 = pow(a.v, p - 1.0);
  return chain(a, xp1 * a.v, xp1 * p);
}

// Seed helpers: turn a plain array of N local coordinates into AD variables.
template <int N>
std::array<Dual<double, N>, N> seed_first(const std::array<double, N>& x) {
  std::array<Dual<double, N>, N> r;
  for (int i = 0; i < N; ++i) r[i] = Dual<double, N>::variable(x[i], i);
  return r;
}
template <int N>
std::array<Dual<Dual<double, N>, N>, N> seed_second(const std::array<double, N>& x) {
  using Inner = Dual<double, N>;
  std::array<Dual<Inner, N>, N> r;
  for (int i = 0; i < N; ++i) {
    r[i].v = Inner::variable(x[i], i);
    r[i].d[i] = Inner(1.0);
  }
  return r;
}

}  // namespace orthograsp
