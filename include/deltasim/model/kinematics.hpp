#pragma once
// Kinematics of the Delta robot in q = (Xp, Yp, Zp, phi1, phi2, phi3): elbows, the loop
// constraints g_i(q) = |p - B_i|^2 - L2_i^2 (report eqs. 54-56), their Jacobian G = dg/dq,
// the bias term (dG/dt) q', forward and inverse kinematics, and singularity measures.
#include <array>
#include <optional>

#include "deltasim/model/model.hpp"
#include "deltasim/model/model_terms.hpp"

namespace deltasim {

/// Everything about chain i that the constraint and its derivatives need.
using ChainPoint = ChainPointT<double>;

ChainPoint chain_point(const Model& model, const Vec6& q, int i);
/// The three chains' points at q: one evaluation of their sines and cosines for every block of
/// a residual that needs them.
using ChainPoints = std::array<ChainPoint, kNumChains>;
ChainPoints chain_points(const Model& model, const Vec6& q);

/// Elbow B_i for motor angle phi_i (eq. 5).
Vec3 elbow_position(const Model& model, int i, double phi);

/// g(q) (3) [m^2]: zero when every forearm has its length L2_i.
Vec3 constraint(const Model& model, const Vec6& q);

/// G(q) = dg/dq (3x6). Row i: 2 d_i^T in the p columns, -2 d_i.e_i in column phi_i.
Mat36 constraint_jacobian(const Model& model, const Vec6& q);

/// g(q) and G(q) v from one evaluation of the chain points: the same numbers as constraint(q)
/// and constraint_jacobian(q) * v (the output samples' diagnostics).
struct ConstraintResidual {
  Vec3 g;   ///< g(q) [m^2]
  Vec3 gv;  ///< G(q) v [m^2/s]
};
ConstraintResidual constraint_and_velocity(const Model& model, const Vec6& q, const Vec6& v);

/// (dG/dt) v (3) [m^2/s^2]: so that g'' = G v' + (dG/dt) v.
Vec3 constraint_bias(const Model& model, const Vec6& q, const Vec6& v);

/// Platform position p for motor angles phi: the intersection of the three spheres of radius
/// L2_i about the elbows, on the branch below the elbows. Empty if the spheres do not meet.
std::optional<Vec3> forward_kinematics(const Model& model, const Vec3& phi);

/// Motor angles for platform position p, elbow-out branch (elbow radially outermost).
/// Empty if some chain cannot reach p.
std::optional<Vec3> inverse_kinematics(const Model& model, const Vec3& p);

/// Joint coordinates q from phi by forward kinematics (empty if not assemblable).
std::optional<Vec6> pose_from_angles(const Model& model, const Vec3& phi);

/// Distance to the singularities, each in [0, 1]; 0 is singular.
struct SingularityMeasures {
  Vec3 serial;      ///< |d_i . e_i| / (L1_i L2_i): the forearm perpendicular to the elbow path
  double parallel;  ///< |det(d_1, d_2, d_3)| / (L2_1 L2_2 L2_3): forearms coplanar or parallel
};
SingularityMeasures singularity_measures(const Model& model, const Vec6& q);

/// Task-space Jacobian J(phi) of report eq. 73 (p' = J phi') from the velocity constraint:
/// J = -G_p^{-1} G_phi.
Mat3 task_jacobian(const Model& model, const Vec6& q);

/// Velocities on G v = 0 from the platform velocity (phi' solved chain by chain).
Vec6 velocity_from_platform(const Model& model, const Vec6& q, const Vec3& platform_velocity);

/// Velocities on G v = 0 from the motor rates (p' = J phi').
Vec6 velocity_from_angles(const Model& model, const Vec6& q, const Vec3& phi_rate);

}  // namespace deltasim
