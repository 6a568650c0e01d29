#include "deltasim/compare/tube.hpp"

#include <algorithm>
#include <cmath>
#include <deque>

namespace deltasim {
namespace {

/// Linear interpolation of (t, y) at x; NaN outside [t.front(), t.back()].
double interpolate(const std::vector<double>& t, const std::vector<double>& y, double x) {
  if (t.empty() || x < t.front() || x > t.back()) return NAN;
  auto hi = std::lower_bound(t.begin(), t.end(), x);
  if (*hi == x) {
    // Repeated time stamps mark events: take the right-hand value.
    auto last = std::upper_bound(hi, t.end(), x) - 1;
    return y[static_cast<std::size_t>(last - t.begin())];
  }
  const auto k = static_cast<std::size_t>(hi - t.begin());
  const double s = (x - t[k - 1]) / (t[k] - t[k - 1]);
  return y[k - 1] + s * (y[k] - y[k - 1]);
}

/// Sliding-window extreme of y over reference times within [t_k - X, t_k + X].
std::vector<double> window_extreme(const std::vector<double>& t, const std::vector<double>& y, double X, bool max) {
  const std::size_t n = t.size();
  std::vector<double> out(n);
  std::deque<std::size_t> q;  // indices with monotone values
  std::size_t right = 0;
  auto better = [max](double a, double b) { return max ? a >= b : a <= b; };
  for (std::size_t k = 0; k < n; ++k) {
    while (right < n && t[right] <= t[k] + X) {
      while (!q.empty() && better(y[right], y[q.back()])) q.pop_back();
      q.push_back(right++);
    }
    while (!q.empty() && t[q.front()] < t[k] - X) q.pop_front();
    out[k] = q.empty() ? NAN : y[q.front()];  // empty only for times that are not ascending
  }
  return out;
}

}  // namespace

TubeResult compare_tube(const std::vector<double>& t_ref, const std::vector<double>& y_ref,
                        const std::vector<double>& t_run, const std::vector<double>& y_run, const TubeTolerance& tol) {
  TubeResult r;
  const std::size_t n = t_ref.size();
  if (n == 0) return r;
  const double tmin = t_ref.front(), tmax = t_ref.back();
  const auto [lo_it, hi_it] = std::minmax_element(y_ref.begin(), y_ref.end());
  const double ymin = *lo_it, ymax = *hi_it;
  // csv-compare's rectangle: half-width X from the time tolerance, half-height Y from the slope.
  // (0 for time = 0 even when the span overflows: 0 * inf would be NaN.)
  const double X = tol.time > 0 ? tol.time * ((tmax - tmin) + std::abs(tmin)) : 0.0;
  const double span = tmax > tmin ? tmax - tmin : 1.0;
  const double Y = std::max(4e-4, (ymax - ymin + std::abs(ymin)) / span) * X;
  // Extremes of the reference polyline over [t - X, t + X]: its samples inside, and its values
  // at the window's ends.
  std::vector<double> upper = window_extreme(t_ref, y_ref, X, true);
  std::vector<double> lower = window_extreme(t_ref, y_ref, X, false);
  if (X > 0) {
    for (std::size_t k = 0; k < n; ++k)
      for (double edge : {std::max(tmin, t_ref[k] - X), std::min(tmax, t_ref[k] + X)}) {
        const double y = interpolate(t_ref, y_ref, edge);
        upper[k] = std::max(upper[k], y);
        lower[k] = std::min(lower[k], y);
      }
  }
  const double range_band = tol.range * (ymax - ymin);

  r.low.resize(n);
  r.high.resize(n);
  r.actual.resize(n);
  r.violation.assign(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const double band = std::max({tol.relative * std::abs(y_ref[k]), range_band, tol.absolute});
    r.low[k] = std::min(lower[k] - Y, y_ref[k] - band);
    r.high[k] = std::max(upper[k] + Y, y_ref[k] + band);
    const bool inside = !t_run.empty() && t_ref[k] >= t_run.front() && t_ref[k] <= t_run.back();
    r.actual[k] = inside ? interpolate(t_run, y_run, t_ref[k]) : NAN;
    double v = 0;
    if (!inside) {
      r.covered = false;
      v = INFINITY;
    } else if (!std::isfinite(r.actual[k]) || !std::isfinite(r.low[k]) || !std::isfinite(r.high[k])) {
      v = INFINITY;  // a NaN compares false with everything: it must not pass for being inside
    } else if (r.actual[k] > r.high[k]) {
      v = r.actual[k] - r.high[k];
    } else if (r.actual[k] < r.low[k]) {
      v = r.low[k] - r.actual[k];
    }
    if (v == INFINITY) {
      r.max_fraction = INFINITY;
    } else {
      const double d = r.actual[k] - y_ref[k];
      const double half = d >= 0 ? r.high[k] - y_ref[k] : y_ref[k] - r.low[k];
      // A zero-width tube (all tolerances 0) is used fully by any difference at all.
      const double f = half > 0 ? std::abs(d) / half : (d == 0 ? 0.0 : INFINITY);
      r.max_fraction = std::max(r.max_fraction, f);
    }
    r.violation[k] = v;
    if (v > 0) ++r.violations;
    if (v > r.max_violation) r.max_violation = v, r.time_of_max = t_ref[k];
  }
  return r;
}

}  // namespace deltasim
