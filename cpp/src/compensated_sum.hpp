#pragma once
#include <cmath>

namespace shapekit {

// Neumaier's compensated sum: exact to a few ulps of the total over millions of terms.
struct CompensatedSum {
  double s = 0.0, c = 0.0;
  void add(double x) {
    const double t = s + x;
    c += std::abs(s) >= std::abs(x) ? (s - t) + x : (x - t) + s;
    s = t;
  }
  // Once the sum overflows, the compensation is inf - inf = NaN: the sum itself is the answer.
  double value() const { return std::isfinite(s) ? s + c : s; }
};

}  // namespace shapekit
