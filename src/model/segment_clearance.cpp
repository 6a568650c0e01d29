#include "deltasim/model/segment_clearance.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace deltasim {
namespace {

// Interval arithmetic in round-to-nearest: a bound may be off by an ulp or so of the numbers
// involved (metres, square metres), far below the slack by which a piece must clear its limits.
// The inputs are finite and bounded (segment_clear checks), so no NaN can hide in a min or max.
struct Interval {
  double lo, hi;
};

Interval hull(double a, double b, double widen) { return {std::min(a, b) - widen, std::max(a, b) + widen}; }
Interval operator+(Interval a, Interval b) { return {a.lo + b.lo, a.hi + b.hi}; }
Interval operator-(Interval a, Interval b) { return {a.lo - b.hi, a.hi - b.lo}; }
Interval operator+(Interval a, double c) { return {a.lo + c, a.hi + c}; }
Interval operator*(double c, Interval a) {
  return c >= 0 ? Interval{c * a.lo, c * a.hi} : Interval{c * a.hi, c * a.lo};
}
Interval operator*(Interval a, Interval b) {
  const double p = a.lo * b.lo, q = a.lo * b.hi, r = a.hi * b.lo, s = a.hi * b.hi;
  return {std::min({p, q, r, s}), std::max({p, q, r, s})};
}
Interval sqr(Interval a) {
  const double l = a.lo * a.lo, h = a.hi * a.hi;
  if (a.lo >= 0) return {l, h};
  if (a.hi <= 0) return {h, l};
  return {0, std::max(l, h)};
}
Interval sqrt_of_positive(Interval a) { return {std::sqrt(a.lo), std::sqrt(a.hi)}; }
Interval divide_by_positive(Interval a, Interval b) { return a * Interval{1 / b.hi, 1 / b.lo}; }
Interval cosine_range(Interval a) { return {std::max(a.lo, -1.0), std::min(a.hi, 1.0)}; }

constexpr double kWiden = 1e-12;        // [m]: the rounding of the path's points and of these bounds
constexpr double kMeasureSlack = 1e-9;  // a proven piece clears each normalised limit by this much
constexpr int kMaxDepth = 30;           // halvings: pieces down to ~1e-9 of the segment
constexpr int kBudget = 4000;           // pieces bounded before leaving the segment to the dense scan

/// What a piece must clear: R^2 - K^2 per chain (reach, and the serial measure, which is
/// sqrt(R^2 - K^2) / L2 on the elbow-out branch) and |det(d1, d2, d3)|.
struct Limits {
  std::array<double, 3> h_min;  // per chain [m^2]
  double det_min;               // [m^3]
};

/// The elbow-out inverse kinematics of chain_inverse_kinematics_t, in closed form without angles:
/// in the chain's plane p = (x, y, z), R^2 = x^2 + z^2, K as there; cos(phi + beta) = K / R picks
/// phi, and the branch with the larger cos(phi) is the sign of z. Bounds d_i over the piece with
/// corners p0 and p1; false if the chain may not reach some point of it or the measure may fail.
bool bound_forearm(const Model& m, const Limits& lim, int i, const Vec3& p0, const Vec3& p1,
                   const std::array<Interval, 3>& world, std::array<Interval, 3>& d) {
  const Chain& c = m.chains[i];
  const double ct = c.cos_theta, st = c.sin_theta, L1 = c.L1, L2 = c.L2;
  // The chain's plane coordinates are linear in p: over the straight piece, their ends bound them.
  const Interval x = hull(p0.x() * ct + p0.y() * st - c.r, p1.x() * ct + p1.y() * st - c.r, kWiden);
  const Interval y = hull(-p0.x() * st + p0.y() * ct, -p1.x() * st + p1.y() * ct, kWiden);
  const Interval& z = world[2];
  const double side = z.hi < -kWiden ? -1.0 : 1.0;  // z.lo > kWiden is checked by the caller otherwise
  const Interval R2 = sqr(x) + sqr(z);
  const Interval K = (0.5 / L1) * (R2 + sqr(y) + (L1 * L1 - L2 * L2));
  const Interval h = R2 - sqr(K);
  if (!(h.lo >= lim.h_min[i])) return false;
  const Interval S = sqrt_of_positive(h);
  const Interval cos_phi = cosine_range(divide_by_positive(x * K + side * (z * S), R2));
  const Interval sin_phi = cosine_range(divide_by_positive(side * (S * x) - K * z, R2));
  const Interval radial = (L1 * cos_phi) + c.r;
  d = {world[0] - ct * radial, world[1] - st * radial, world[2] + L1 * sin_phi};
  return true;
}

bool piece_clear(const Model& m, const Limits& lim, const Vec3& p0, const Vec3& p1) {
  const std::array<Interval, 3> world{hull(p0.x(), p1.x(), kWiden), hull(p0.y(), p1.y(), kWiden),
                                      hull(p0.z(), p1.z(), kWiden)};
  // At z = 0 the two branches swap (cos(phi) ties): a piece must lie wholly on one side.
  if (!(world[2].hi < -kWiden || world[2].lo > kWiden)) return false;
  std::array<std::array<Interval, 3>, kNumChains> d;
  for (int i = 0; i < kNumChains; ++i)
    if (!bound_forearm(m, lim, i, p0, p1, world, d[i])) return false;
  const auto& [a, b, c] = d;
  const Interval det =
      a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
  return det.lo >= lim.det_min || det.hi <= -lim.det_min;
}

}  // namespace

bool segment_clear(const Model& model, const SafetyConfig& safety, const Vec3& a, const Vec3& b) {
  // No reachable point lies farther out than this; beyond it (or at NaN) there is nothing to show.
  double reach = 0.0;
  for (const Chain& c : model.chains) reach = std::max(reach, c.L1 + c.L2 + std::abs(c.r));
  if (!(std::max(a.norm(), b.norm()) <= 2 * reach)) return false;
  const double serial = std::max(safety.serial_margin, 0.0) + kMeasureSlack;
  const auto& c = model.chains;
  Limits lim{{}, (std::max(safety.parallel_margin, 0.0) + kMeasureSlack) * c[0].L2 * c[1].L2 * c[2].L2};
  for (int i = 0; i < kNumChains; ++i) lim.h_min[i] = serial * serial * c[i].L2 * c[i].L2;
  if (!(lim.h_min[0] > 0 && lim.h_min[1] > 0 && lim.h_min[2] > 0 && lim.det_min > 0)) return false;  // a NaN margin
  // Depth first, halving the pieces that cannot be shown clear: the stack holds one waiting
  // sibling per level.
  struct Piece {
    double u0, u1;
    int depth;
  };
  std::array<Piece, kMaxDepth + 2> stack;
  int top = 0, spent = 0;
  stack[top++] = {0.0, 1.0, 0};
  const Vec3 step = b - a;
  while (top > 0) {
    const Piece piece = stack[--top];
    if (++spent > kBudget) return false;
    const Vec3 p0 = a + piece.u0 * step, p1 = piece.u1 == 1.0 ? b : Vec3(a + piece.u1 * step);
    if (piece_clear(model, lim, p0, p1)) continue;
    if (piece.depth == kMaxDepth) return false;
    const double mid = 0.5 * (piece.u0 + piece.u1);
    stack[top++] = {mid, piece.u1, piece.depth + 1};
    stack[top++] = {piece.u0, mid, piece.depth + 1};
  }
  return true;
}

}  // namespace deltasim
