#pragma once
// The reachable workspace of a robot on a regular grid: where the platform reaches in the
// simulator's assembly (model/reach.hpp), and there how well conditioned the task-space Jacobian
// is, how far the pose is from either singularity, and what the motors must hold at rest.
#include <cstdint>

#include <Eigen/Core>

#include "deltasim/model/model.hpp"
#include "deltasim/model/robot_config.hpp"

namespace deltasim {

inline constexpr int kDefaultWorkspaceResolution = 41;
/// 201^3 points keep the map under half a gigabyte.
inline constexpr int kMaxWorkspaceResolution = 201;

/// The grid: `resolution` points per axis over a box that holds every reachable point.
struct WorkspaceGrid {
  int resolution = kDefaultWorkspaceResolution;
};

/// A box around the workspace from the geometry: every point the platform reaches lies within
/// L2 of each chain's vertical plane and within L1 + L2 of each shoulder, so |x| <= 2 L2/sqrt(3),
/// |y| <= L2 (and both within r + L1 + L2), from the base plane down to -(L1 + L2).
struct WorkspaceBox {
  Vec3 lower = Vec3::Zero();
  Vec3 upper = Vec3::Zero();
};
WorkspaceBox workspace_box(const Model& model);

struct WorkspaceMap {
  using Flags = Eigen::Array<std::uint8_t, Eigen::Dynamic, 1>;
  using PerMotor = Eigen::Array<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

  Eigen::ArrayXd x, y, z;  ///< grid axes [m]
  // One entry per grid point, x slowest and z fastest: index(ix, iy, iz). NaN where unreachable.
  Flags reachable;                   ///< 1 where every arm reaches in the simulator's assembly
  Flags safe;                        ///< reachable and clear of the case's singularity margins
  Eigen::ArrayXd condition_number;   ///< of the task-space Jacobian (p' = J phi'); >= 1
  Eigen::ArrayXd serial_distance;    ///< smallest serial measure over the arms, in [0, 1]
  Eigen::ArrayXd parallel_distance;  ///< parallel measure, in [0, 1]
  PerMotor holding_torque;           ///< static holding torque per motor [N m]

  Eigen::Index points() const { return reachable.size(); }
  Eigen::Index index(Eigen::Index ix, Eigen::Index iy, Eigen::Index iz) const {
    return (ix * y.size() + iy) * z.size() + iz;
  }
  Eigen::Index reachable_points() const;
  double reachable_fraction() const;
  /// Reachable points times the volume of one grid cell [m^3].
  double reachable_volume() const;
};

/// Maps the workspace of `model`; `safety` decides `safe`. Throws InputError (exit 2) for a
/// resolution outside [2, kMaxWorkspaceResolution].
WorkspaceMap workspace_map(const Model& model, const SafetyConfig& safety, const WorkspaceGrid& grid);

}  // namespace deltasim
