#pragma once
// Brent's one-dimensional minimization on an interval: golden-section steps, replaced by a
// parabola through the three best points whenever that parabola's vertex is trustworthy.
// (R. P. Brent, Algorithms for Minimization without Derivatives, 1973, ch. 5; the dissertation
// used the Numerical Recipes version, App. B.) Written here from the method's description.
#include <cmath>

namespace infermod::detail {

struct LineMinimum {
  double t = 0;      ///< abscissa of the minimum found
  double value = 0;  ///< f(t)
  int evaluations = 0;
};

/// Minimum of f over [lo, hi] starting from start (lo < start < hi), to within about tol in t.
template <class F>
LineMinimum brent_minimize(F&& f, double lo, double hi, double start, double tol, int max_evaluations) {
  constexpr double kGolden = 0.38196601125010515;  // (3 - sqrt 5) / 2
  constexpr double kEps = 1.5e-8;                  // ~ sqrt of double epsilon
  double a = lo, b = hi;
  double x = start, w = start, v = start;  // best, second best, previous second best
  double fx = f(x), fw = fx, fv = fx;
  double step = 0, prev_step = 0;           // last step and the one before
  int evaluations = 1;
  while (evaluations < max_evaluations) {
    const double mid = 0.5 * (a + b);
    const double tol1 = kEps * std::fabs(x) + tol;
    const double tol2 = 2 * tol1;
    if (std::fabs(x - mid) <= tol2 - 0.5 * (b - a)) break;  // the interval is small enough
    bool golden = true;
    if (std::fabs(prev_step) > tol1) {
      // Vertex of the parabola through (x, fx), (w, fw), (v, fv), as x + p / q.
      const double r = (x - w) * (fx - fv);
      double q = (x - v) * (fx - fw);
      double p = (x - v) * q - (x - w) * r;
      q = 2 * (q - r);
      if (q > 0) p = -p; else q = -q;
      const double older = prev_step;
      prev_step = step;
      // Accept it when it lies inside the interval and moves less than half the step before
      // last (so the steps keep shrinking); otherwise fall back to golden section.
      if (std::fabs(p) < std::fabs(0.5 * q * older) && p > q * (a - x) && p < q * (b - x)) {
        step = p / q;
        const double u = x + step;
        if (u - a < tol2 || b - u < tol2) step = x < mid ? tol1 : -tol1;
        golden = false;
      }
    }
    if (golden) {
      prev_step = x < mid ? b - x : a - x;
      step = kGolden * prev_step;
    }
    const double u = std::fabs(step) >= tol1 ? x + step : x + (step > 0 ? tol1 : -tol1);
    const double fu = f(u);
    ++evaluations;
    if (fu <= fx) {
      (u < x ? b : a) = x;
      v = w; fv = fw;
      w = x; fw = fx;
      x = u; fx = fu;
    } else {
      (u < x ? a : b) = u;
      if (fu <= fw || w == x) {
        v = w; fv = fw;
        w = u; fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u; fv = fu;
      }
    }
  }
  return {x, fx, evaluations};
}

}  // namespace infermod::detail
