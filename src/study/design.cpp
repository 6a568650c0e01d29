#include "deltasim/study/design.hpp"

// The design of experiments: a study definition's points, from its grid axes, zipped groups and
// random samples (plain Monte Carlo or Latin hypercube), the same on every platform.
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>

#include <fmt/format.h>

namespace deltasim {
namespace {

/// The standard normal quantile (Acklam's rational approximation, relative error < 1.2e-9).
double normal_quantile(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01, -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  constexpr double low = 0.02425;
  if (p < low) {
    const double q = std::sqrt(-2 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (p > 1 - low) return -normal_quantile(1 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

/// Uniform on (0, 1) from the generator's bits: the same numbers on every platform (the
/// standard distributions are implementation-defined).
double open_unit(std::mt19937_64& rng) { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; }

/// samples x parameters values of the unit cube: independent, or one per stratum in each column.
std::vector<std::vector<double>> unit_samples(const StudyDefinition& s) {
  std::mt19937_64 rng(s.seed);
  const auto n = static_cast<std::size_t>(s.samples), d = s.random.size();
  std::vector<std::vector<double>> u(n, std::vector<double>(d));
  if (!s.latin_hypercube) {
    for (auto& row : u)
      for (double& x : row) x = open_unit(rng);
    return u;
  }
  for (std::size_t j = 0; j < d; ++j) {
    std::vector<std::size_t> strata(n);
    std::iota(strata.begin(), strata.end(), 0);
    for (std::size_t i = n; i > 1; --i) std::swap(strata[i - 1], strata[rng() % i]);  // Fisher-Yates
    for (std::size_t i = 0; i < n; ++i)
      u[i][j] = (static_cast<double>(strata[i]) + open_unit(rng)) / static_cast<double>(n);
  }
  return u;
}

}  // namespace

std::vector<std::string> varied_keys(const StudyDefinition& s) {
  std::vector<std::string> keys;
  for (const auto& a : s.grid) keys.push_back(a.key);
  for (const auto& z : s.zipped)
    for (const auto& a : z.axes) keys.push_back(a.key);
  for (const auto& p : s.random) keys.push_back(p.key);
  return keys;
}

std::vector<std::string> label_names(const StudyDefinition& s) {
  std::vector<std::string> names;
  for (const auto& z : s.zipped) names.insert(names.end(), z.names.begin(), z.names.end());
  return names;
}

std::vector<StudyPoint> expand_study(const StudyDefinition& s) {
  // Mixed-radix counter over the grid axes, the zip groups and the samples (last fastest).
  std::vector<std::size_t> radix;
  for (const auto& a : s.grid) radix.push_back(a.values.size());
  for (const auto& z : s.zipped) radix.push_back(z.axes.front().values.size());
  if (s.samples > 0) radix.push_back(static_cast<std::size_t>(s.samples));
  const auto u = unit_samples(s);
  std::vector<StudyPoint> points;
  std::vector<std::size_t> index(radix.size(), 0);
  for (bool more = true; more;) {
    StudyPoint p;
    p.overrides = s.fixed;
    std::size_t r = 0;
    for (const auto& a : s.grid) p.values.emplace_back(a.key, a.values[index[r++]]);
    for (const auto& z : s.zipped) {
      for (const auto& a : z.axes) p.values.emplace_back(a.key, a.values[index[r]]);
      for (std::size_t j = 0; j < z.names.size(); ++j) p.labels.emplace_back(z.names[j], z.labels[index[r]][j]);
      ++r;
    }
    if (s.samples > 0) {
      const auto& row = u[index[r]];
      for (std::size_t j = 0; j < s.random.size(); ++j) {
        const RandomParameter& q = s.random[j];
        const double x = q.distribution == RandomParameter::Distribution::uniform
                             ? q.low + (q.high - q.low) * row[j]
                             : q.mean + q.std * normal_quantile(row[j]);
        p.values.emplace_back(q.key, fmt::format("{}", x));
      }
    }
    for (const auto& [key, value] : p.values) p.overrides.push_back(key + "=" + value);
    points.push_back(std::move(p));
    more = false;
    for (std::size_t k = radix.size(); k-- > 0;) {
      if (++index[k] < radix[k]) {
        more = true;
        break;
      }
      index[k] = 0;
    }
  }
  return points;
}

}  // namespace deltasim
