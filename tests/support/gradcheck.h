#pragma once
// Central finite differences for checking analytic gradients in double.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace sppnet::test {

// d f / d x[i] for every i by central differences; x is perturbed in place and restored.
inline std::vector<double> numeric_gradient(std::vector<double>& x, const std::function<double()>& f,
                                            double h = 1e-5) {
  std::vector<double> g(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const double keep = x[i];
    x[i] = keep + h;
    const double up = f();
    x[i] = keep - h;
    const double down = f();
    x[i] = keep;
    g[i] = (up - down) / (2 * h);
  }
  return g;
}

// Every component agrees to `rel` relative to its size, with an absolute floor for components near zero
// (where central differences carry ~1e-10 of rounding error).
inline void expect_gradient_near(const std::vector<double>& analytic, const std::vector<double>& numeric,
                                 const std::string& what, double rel = 1e-6, double abs_floor = 1e-9) {
  ASSERT_EQ(analytic.size(), numeric.size()) << what;
  for (size_t i = 0; i < analytic.size(); ++i) {
    const double tol = rel * std::max(std::fabs(analytic[i]), std::fabs(numeric[i])) + abs_floor;
    EXPECT_NEAR(analytic[i], numeric[i], tol) << what << "[" << i << "]";
  }
}

}  // namespace sppnet::test
