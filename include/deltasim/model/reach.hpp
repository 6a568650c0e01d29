#pragma once
// Which platform points the robot reaches in the assembly the simulator uses (each chain's
// elbow-out inverse kinematics, with the platform on the side of the elbows that forward
// kinematics returns), and the words for a point it does not reach.
#include <optional>
#include <string>
#include <vector>

#include "deltasim/model/model.hpp"

namespace deltasim {

/// How far forward kinematics of the inverse-kinematics angles may land from the point [m].
inline constexpr double kReachRoundTripTolerance = 1e-9;

/// The arms (1-based) whose chain cannot put its forearm end at p.
std::vector<int> arms_out_of_reach(const Model& model, const Vec3& p);

/// The motor angles for p when p is reachable in the simulator's assembly: every chain's
/// inverse kinematics exists and forward kinematics of those angles returns p. Empty otherwise.
std::optional<Vec3> assembly_angles(const Model& model, const Vec3& p);

/// Heights z [m] below the base plane.
struct HeightRange {
  double lowest = 0;
  double highest = 0;
};

/// The heights below the base plane at which the platform reaches (x, y) in that assembly,
/// from a scan in z whose ends are refined by bisection (highest = 0 when it reaches up to the
/// base plane). Empty if it reaches no height there.
std::optional<HeightRange> reachable_height_range(const Model& model, double x, double y);

/// Why p is out of reach: which arms cannot reach it and the reachable heights at its (x, y).
std::string out_of_reach_reason(const Model& model, const Vec3& p);

}  // namespace deltasim
