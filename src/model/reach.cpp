#include "deltasim/model/reach.hpp"

#include <fmt/format.h>

#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/model_terms.hpp"

namespace deltasim {
namespace {

// The scan must be fine enough not to step over a thin reachable band; its ends are then
// bisected, so the range is exact to kBisections halvings of one scan step.
constexpr int kHeightScanSteps = 2000;
constexpr int kBisections = 60;

bool reachable(const Model& model, double x, double y, double z) {
  return assembly_angles(model, Vec3(x, y, z)).has_value();
}

/// The boundary between a reachable height and an unreachable one.
double bisect_boundary(const Model& model, double x, double y, double inside, double outside) {
  for (int k = 0; k < kBisections; ++k) {
    const double mid = 0.5 * (inside + outside);
    (reachable(model, x, y, mid) ? inside : outside) = mid;
  }
  return inside;
}

std::string arm_list(const std::vector<int>& arms) {
  if (arms.size() == 1) return fmt::format("arm {} cannot", arms[0]);
  std::string s = "arms";
  for (std::size_t k = 0; k < arms.size(); ++k)
    s += fmt::format("{}{}", k == 0 ? " " : (k + 1 == arms.size() ? " and " : ", "), arms[k]);
  return s + " cannot";
}

}  // namespace

std::vector<int> arms_out_of_reach(const Model& model, const Vec3& p) {
  std::vector<int> arms;
  for (int i = 0; i < kNumChains; ++i) {
    double phi = 0;
    if (!chain_inverse_kinematics_t<double>(model, p, i, phi)) arms.push_back(i + 1);
  }
  return arms;
}

std::optional<Vec3> assembly_angles(const Model& model, const Vec3& p) {
  auto phi = inverse_kinematics(model, p);  // (not const: returned by move)
  if (!phi) return std::nullopt;
  // Above the elbows the chains close too, but forward kinematics (and so the simulator) takes
  // the mirror point below them: that pose belongs to another assembly.
  const auto back = forward_kinematics(model, *phi);
  if (!back || !((*back - p).norm() <= kReachRoundTripTolerance)) return std::nullopt;
  return phi;
}

std::optional<HeightRange> reachable_height_range(const Model& model, double x, double y) {
  // No point is farther below the base than the longest arm and forearm stretched in line.
  const double bottom = -longest_reach(model);
  const double step = -bottom / kHeightScanSteps;
  std::optional<int> first, last;
  for (int k = 0; k < kHeightScanSteps; ++k) {  // z = 0 (the base plane) is never reached
    if (!reachable(model, x, y, bottom + k * step)) continue;
    if (!first) first = k;
    last = k;
  }
  if (!first) return std::nullopt;
  HeightRange range;
  const double low = bottom + *first * step, high = bottom + *last * step;
  range.lowest = *first == 0 ? low : bisect_boundary(model, x, y, low, low - step);
  // Reachable just below the base plane: the range ends at the plane (the case requires z < 0).
  range.highest = *last == kHeightScanSteps - 1 ? 0.0 : bisect_boundary(model, x, y, high, high + step);
  return range;
}

std::string out_of_reach_reason(const Model& model, const Vec3& p) {
  const std::vector<int> arms = arms_out_of_reach(model, p);
  std::string s =
      arms.empty() ? "the platform would be above the elbows (the other assembly)" : arm_list(arms) + " reach it";
  const auto range = reachable_height_range(model, p.x(), p.y());
  if (range)
    s += fmt::format(
        "; at (x, y) = ({:.6g}, {:.6g}) m the platform reaches z from {:.6g} m to {}", p.x(), p.y(), range->lowest,
        range->highest == 0.0 ? std::string("the base plane (z = 0)") : fmt::format("{:.6g} m", range->highest));
  else
    s += fmt::format("; at (x, y) = ({:.6g}, {:.6g}) m the platform reaches no height", p.x(), p.y());
  return s;
}

}  // namespace deltasim
