// A minimal test harness: CHECK_* macros count failures; main returns non-zero on any.
#pragma once

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace check {

inline int& failures() {
  static int n = 0;
  return n;
}
inline int& checks() {
  static int n = 0;
  return n;
}

inline void report(bool ok, const char* file, int line, const std::string& what) {
  ++checks();
  if (!ok) {
    ++failures();
    std::printf("FAIL %s:%d: %s\n", file, line, what.c_str());
  }
}

struct Case {
  const char* name;
  std::function<void()> fn;
};
inline std::vector<Case>& cases() {
  static std::vector<Case> c;
  return c;
}
struct Register {
  Register(const char* name, std::function<void()> fn) { cases().push_back({name, std::move(fn)}); }
};

inline int run_all() {
  for (const auto& c : cases()) {
    const int before = failures();
    try {
      c.fn();
    } catch (const std::exception& e) {
      ++failures();
      std::printf("FAIL %s: exception: %s\n", c.name, e.what());
    }
    std::printf("%s %s\n", failures() == before ? "ok  " : "FAIL", c.name);
  }
  std::printf("%d checks, %d failed\n", checks(), failures());
  return failures() == 0 ? 0 : 1;
}

}  // namespace check

#define CHECK_CAT2(a, b) a##b
#define CHECK_CAT(a, b) CHECK_CAT2(a, b)
#define TEST_CASE(name)                                                      \
  static void name();                                                        \
  static check::Register CHECK_CAT(reg_, name)(#name, name);                 \
  static void name()

#define CHECK(cond) check::report((cond), __FILE__, __LINE__, #cond)
// |a - b| <= tol  (absolute)
#define CHECK_NEAR(a, b, tol)                                                                        \
  do {                                                                                              \
    const double a_ = (a), b_ = (b), t_ = (tol);                                                    \
    check::report(std::abs(a_ - b_) <= t_, __FILE__, __LINE__,                                      \
                  std::string(#a " = ") + std::to_string(a_) + " vs " #b " = " + std::to_string(b_) + \
                      " (|diff| " + std::to_string(std::abs(a_ - b_)) + " > tol " + std::to_string(t_) + ")"); \
  } while (0)
#define CHECK_THROWS(expr, type)          \
  do {                                    \
    bool thrown_ = false;                 \
    try {                                 \
      expr;                               \
    } catch (const type&) {               \
      thrown_ = true;                     \
    }                                     \
    check::report(thrown_, __FILE__, __LINE__, "expected " #type " from " #expr); \
  } while (0)

#define TEST_MAIN() \
  int main() { return check::run_all(); }
