#pragma once
// Static equilibrium: the motor torques that hold a pose at rest and the multipliers that go with
// them (Q + S tau + G^T lambda = 0 with v = 0, q'' = 0).
#include "deltasim/model/model.hpp"

namespace deltasim {

struct StaticEquilibrium {
  Vec3 torque;      ///< holding torque per motor [N m]
  Vec3 multiplier;  ///< lambda [N/m]
};

/// Throws std::domain_error at a parallel singularity (G_p singular).
StaticEquilibrium static_equilibrium(const Model& model, const Vec6& q);

}  // namespace deltasim
