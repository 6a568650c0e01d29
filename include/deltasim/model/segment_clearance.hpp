#pragma once
// A proof, by interval bounds rather than samples, that a straight platform move stays inside the
// workspace and clear of the singularity margins: the quick way for check_trajectory to accept a
// path. It never decides against a path; check_trajectory's dense scan does that when this
// cannot show the path clear.
#include "deltasim/model/model.hpp"
#include "deltasim/model/robot_config.hpp"

namespace deltasim {

/// True when every point of the segment from a to b is reachable by each chain's inverse
/// kinematics with the serial and parallel singularity measures at or above the margins, shown
/// by bounding the measures over ever shorter pieces of the segment. False when a point fails,
/// or lies too close to a limit to tell within the work budget.
bool segment_clear(const Model& model, const SafetyConfig& safety, const Vec3& a, const Vec3& b);

}  // namespace deltasim
