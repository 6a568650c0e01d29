#pragma once
// Distance-to-singularity checks against the case's safety margins, shared by case validation
// (the initial pose) and the run loop (every step).
#include <optional>
#include <string>

#include "deltasim/model/model.hpp"
#include "deltasim/model/robot_config.hpp"

namespace deltasim {

/// Which measure is below its margin, with its value, or nothing when q is safe.
std::optional<std::string> singularity_violation(const Model& model, const SafetyConfig& safety, const Vec6& q);

}  // namespace deltasim
