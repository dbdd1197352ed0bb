// A minimal test harness: TEST_CASE registers a function, CHECK* record failures, main() runs all
// and prints the plain "N passed, N failed" line that CI reads.
#pragma once
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace cdpr_test {

struct Case {
  const char* name;
  std::function<void()> fn;
};

inline std::vector<Case>& registry() {
  static std::vector<Case> cases;
  return cases;
}
inline int& failures_in_case() {
  static int n = 0;
  return n;
}
struct Registrar {
  Registrar(const char* name, std::function<void()> fn) { registry().push_back({name, std::move(fn)}); }
};

inline void fail(const char* file, int line, const std::string& what) {
  ++failures_in_case();
  std::printf("  FAIL %s:%d: %s\n", file, line, what.c_str());
}

}  // namespace cdpr_test

#define CDPR_CAT2(a, b) a##b
#define CDPR_CAT(a, b) CDPR_CAT2(a, b)
// Names made unique by __COUNTER__ (not __LINE__), so that test files can share a translation
// unit (CMake's unity build, which the sanitizer build uses to compile Eigen once per batch).
#define TEST_CASE(name) CDPR_TEST_CASE_WITH_ID(name, __COUNTER__)
#define CDPR_TEST_CASE_WITH_ID(name, id)                                                 \
  static void CDPR_CAT(test_fn_, id)();                                                 \
  static cdpr_test::Registrar CDPR_CAT(test_reg_, id)(name, CDPR_CAT(test_fn_, id));    \
  static void CDPR_CAT(test_fn_, id)()

#define CHECK(cond)                                                  \
  do {                                                               \
    if (!(cond)) cdpr_test::fail(__FILE__, __LINE__, "CHECK(" #cond ")"); \
  } while (0)

// |a - b| <= tol, and both finite.
#define CHECK_NEAR(a, b, tol)                                                                      \
  do {                                                                                             \
    const double cdpr_a_ = (a), cdpr_b_ = (b), cdpr_t_ = (tol);                                    \
    if (!(std::isfinite(cdpr_a_) && std::isfinite(cdpr_b_) && std::fabs(cdpr_a_ - cdpr_b_) <= cdpr_t_)) { \
      char buf_[256];                                                                              \
      std::snprintf(buf_, sizeof buf_, "CHECK_NEAR(%s, %s): %.17g vs %.17g, tol %.3g", #a, #b,     \
                    cdpr_a_, cdpr_b_, cdpr_t_);                                                     \
      cdpr_test::fail(__FILE__, __LINE__, buf_);                                                   \
    }                                                                                              \
  } while (0)
