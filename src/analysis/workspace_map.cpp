#include "deltasim/analysis/workspace_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>
#include <Eigen/SVD>

#include "deltasim/error.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/reach.hpp"
#include "deltasim/model/safety.hpp"
#include "deltasim/model/statics.hpp"

namespace deltasim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double condition_number(const Mat3& J) {
  const Vec3 sv = Eigen::JacobiSVD<Mat3>(J).singularValues();
  const double c = sv[0] / sv[2];
  // A singular or non-finite Jacobian is infinitely ill-conditioned, never "NaN = unreachable".
  return std::isfinite(c) ? c : std::numeric_limits<double>::infinity();
}

}  // namespace

WorkspaceBox workspace_box(const Model& model) {
  WorkspaceBox box;
  if (model.symmetric) {
    const Chain& c = model.chains[0];
    const double reach = c.L1 + c.L2;
    const double radial = c.r + reach;
    // A forearm end is at most L2 from its chain's vertical plane through the axis; the three
    // planes at theta_i = 0, 2pi/3, 4pi/3 bound a hexagon: |x| <= 2 L2 / sqrt(3), |y| <= L2.
    const double half_x = std::min(radial, 2.0 * c.L2 / std::sqrt(3.0));
    const double half_y = std::min(radial, c.L2);
    box.lower = Vec3(-half_x, -half_y, -reach);
    box.upper = Vec3(half_x, half_y, 0.0);
    return box;
  }
  // Any other robot: p lies within L1_i + L2_i of the point at r_i on chain i's ray (the
  // shoulder with the platform offset folded in), so in the intersection of the three balls' boxes.
  box.lower = Vec3::Constant(-std::numeric_limits<double>::infinity());
  box.upper = Vec3::Constant(std::numeric_limits<double>::infinity());
  for (const Chain& c : model.chains) {
    const Vec3 centre(c.r * c.cos_theta, c.r * c.sin_theta, 0.0);
    const double reach = c.L1 + c.L2;
    box.lower = box.lower.cwiseMax(centre - Vec3::Constant(reach));
    box.upper = box.upper.cwiseMin(centre + Vec3::Constant(reach));
  }
  box.upper.z() = 0.0;
  return box;
}

Eigen::Index WorkspaceMap::reachable_points() const { return (reachable != 0).count(); }

double WorkspaceMap::reachable_fraction() const {
  return points() == 0 ? 0.0 : static_cast<double>(reachable_points()) / static_cast<double>(points());
}

double WorkspaceMap::reachable_volume() const {
  auto spacing = [](const Eigen::ArrayXd& a) { return a.size() > 1 ? a[1] - a[0] : 0.0; };
  return static_cast<double>(reachable_points()) * spacing(x) * spacing(y) * spacing(z);
}

WorkspaceMap workspace_map(const Model& model, const SafetyConfig& safety, const WorkspaceGrid& grid) {
  const int n = grid.resolution;
  if (n < 2 || n > kMaxWorkspaceResolution)
    throw InputError(fmt::format("workspace: the resolution must be between 2 and {} points per axis, got {}",
                                 kMaxWorkspaceResolution, n));
  const WorkspaceBox box = workspace_box(model);
  WorkspaceMap map;
  map.x = Eigen::ArrayXd::LinSpaced(n, box.lower.x(), box.upper.x());
  map.y = Eigen::ArrayXd::LinSpaced(n, box.lower.y(), box.upper.y());
  map.z = Eigen::ArrayXd::LinSpaced(n, box.lower.z(), box.upper.z());
  const Eigen::Index points = static_cast<Eigen::Index>(n) * n * n;
  map.reachable = WorkspaceMap::Flags::Zero(points);
  map.safe = WorkspaceMap::Flags::Zero(points);
  map.condition_number = Eigen::ArrayXd::Constant(points, kNaN);
  map.serial_distance = Eigen::ArrayXd::Constant(points, kNaN);
  map.parallel_distance = Eigen::ArrayXd::Constant(points, kNaN);
  map.holding_torque = WorkspaceMap::PerMotor::Constant(points, 3, kNaN);
  for (Eigen::Index ix = 0; ix < n; ++ix)
    for (Eigen::Index iy = 0; iy < n; ++iy)
      for (Eigen::Index iz = 0; iz < n; ++iz) {
        const Vec3 p(map.x[ix], map.y[iy], map.z[iz]);
        const auto phi = assembly_angles(model, p);
        if (!phi) continue;
        const Eigen::Index k = map.index(ix, iy, iz);
        const Vec6 q = (Vec6() << p, *phi).finished();
        map.reachable[k] = 1;
        map.safe[k] = singularity_violation(model, safety, q) ? 0 : 1;
        map.condition_number[k] = condition_number(task_jacobian(model, q));
        const SingularityMeasures s = singularity_measures(model, q);
        map.serial_distance[k] = s.serial.minCoeff();
        map.parallel_distance[k] = s.parallel;
        try {
          map.holding_torque.row(k) = static_equilibrium(model, q).torque.transpose().array();
        } catch (const std::domain_error&) {
          // At a parallel singularity no finite torque holds the pose: it stays NaN.
        }
      }
  return map;
}

}  // namespace deltasim
