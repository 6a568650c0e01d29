#include "deltasim/model/kinematics.hpp"

#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace deltasim {

Vec3 elbow_position(const Model& model, int i, double phi) {
  const Chain& c = model.chains[i];
  const double radial = c.r + c.L1 * std::cos(phi);
  return {radial * c.cos_theta, radial * c.sin_theta, -c.L1 * std::sin(phi)};
}

ChainPoint chain_point(const Model& model, const Vec6& q, int i) {
  return chain_point_t<double>(model, q.segment<3>(kPlatform), q[kArms + i], i);
}

ChainPoints chain_points(const Model& model, const Vec6& q) {
  return {chain_point(model, q, 0), chain_point(model, q, 1), chain_point(model, q, 2)};
}

Vec3 constraint(const Model& model, const Vec6& q) {
  Vec3 g;
  for (int i = 0; i < kNumChains; ++i) {
    const ChainPoint cp = chain_point(model, q, i);
    g[i] = cp.d.squaredNorm() - model.chains[i].L2 * model.chains[i].L2;
  }
  return g;
}

Mat36 constraint_jacobian(const Model& model, const Vec6& q) {
  Mat36 G = Mat36::Zero();
  for (int i = 0; i < kNumChains; ++i) {
    const ChainPoint cp = chain_point(model, q, i);
    G.block<1, 3>(i, kPlatform) = 2.0 * cp.d.transpose();
    G(i, kArms + i) = -2.0 * cp.d.dot(cp.e);
  }
  return G;
}

ConstraintResidual constraint_and_velocity(const Model& model, const Vec6& q, const Vec6& v) {
  // constraint() and constraint_jacobian() term by term, sharing the chain points (sin and cos).
  ConstraintResidual r;
  Mat36 G = Mat36::Zero();
  for (int i = 0; i < kNumChains; ++i) {
    const ChainPoint cp = chain_point(model, q, i);
    r.g[i] = cp.d.squaredNorm() - model.chains[i].L2 * model.chains[i].L2;
    G.block<1, 3>(i, kPlatform) = 2.0 * cp.d.transpose();
    G(i, kArms + i) = -2.0 * cp.d.dot(cp.e);
  }
  r.gv = G * v;
  return r;
}

Vec3 constraint_bias(const Model& model, const Vec6& q, const Vec6& v) {
  Vec3 b;
  for (int i = 0; i < kNumChains; ++i) {
    const ChainPoint cp = chain_point(model, q, i);
    const double rate = v[kArms + i];
    const Vec3 w = v.segment<3>(kPlatform) - cp.e * rate;  // d' = p' - B_i'
    b[i] = 2.0 * w.squaredNorm() - 2.0 * cp.d.dot(cp.f) * rate * rate;
  }
  return b;
}

std::optional<Vec3> forward_kinematics(const Model& model, const Vec3& phi) {
  // Trilateration (spheres of radius L2_i about the elbows) in a frame spanned by the three elbows.
  const Vec3 c1 = elbow_position(model, 0, phi[0]);
  const Vec3 c2 = elbow_position(model, 1, phi[1]);
  const Vec3 c3 = elbow_position(model, 2, phi[2]);
  const double d = (c2 - c1).norm();
  if (!(d > 1e-12)) return std::nullopt;
  const Vec3 ex = (c2 - c1) / d;
  const double i = ex.dot(c3 - c1);
  Vec3 ey = c3 - c1 - i * ex;
  const double j = ey.norm();
  if (!(j > 1e-12)) return std::nullopt;  // elbows collinear
  ey /= j;
  const Vec3 ez = ex.cross(ey);
  const double R1 = model.chains[0].L2, R2 = model.chains[1].L2, R3 = model.chains[2].L2;
  // Equal forearms: the symmetric robot's formulas as they were (a contracted R1^2 - R2^2 need
  // not be exactly 0).
  const bool equal = R1 == R2 && R2 == R3;
  const double x = equal ? d / 2.0 : d / 2.0 + (R1 * R1 - R2 * R2) / (2.0 * d);
  const double y =
      equal ? (i * i + j * j - 2.0 * i * x) / (2.0 * j) : (R1 * R1 - R3 * R3 + i * i + j * j - 2.0 * i * x) / (2.0 * j);
  const double z2 = R1 * R1 - x * x - y * y;
  if (!(z2 >= 0.0)) return std::nullopt;
  const double z = std::sqrt(z2);
  const Vec3 a = c1 + x * ex + y * ey + z * ez;
  const Vec3 b = c1 + x * ex + y * ey - z * ez;
  return a.z() < b.z() ? a : b;
}

std::optional<Vec3> inverse_kinematics(const Model& model, const Vec3& p) {
  Vec3 phi;
  for (int i = 0; i < kNumChains; ++i)
    if (!chain_inverse_kinematics_t<double>(model, p, i, phi[i])) return std::nullopt;
  return phi;
}

std::optional<Vec6> pose_from_angles(const Model& model, const Vec3& phi) {
  const auto p = forward_kinematics(model, phi);
  if (!p) return std::nullopt;
  Vec6 q;
  q << *p, phi;
  return q;
}

SingularityMeasures singularity_measures(const Model& model, const Vec6& q) {
  SingularityMeasures s;
  Mat3 D;
  for (int i = 0; i < kNumChains; ++i) {
    const ChainPoint cp = chain_point(model, q, i);
    s.serial[i] = std::abs(cp.d.dot(cp.e)) / (model.chains[i].L1 * model.chains[i].L2);
    D.col(i) = cp.d;
  }
  s.parallel = std::abs(D.determinant()) / (model.chains[0].L2 * model.chains[1].L2 * model.chains[2].L2);
  return s;
}

Mat3 task_jacobian(const Model& model, const Vec6& q) {
  const Mat36 G = constraint_jacobian(model, q);
  const Mat3 Gp = G.leftCols<3>();
  const Mat3 Gphi = G.rightCols<3>();
  return -Gp.partialPivLu().solve(Gphi);
}

Vec6 velocity_from_platform(const Model& model, const Vec6& q, const Vec3& platform_velocity) {
  const Mat36 G = constraint_jacobian(model, q);
  Vec6 v;
  v.head<3>() = platform_velocity;
  for (int i = 0; i < kNumChains; ++i)
    v[kArms + i] = -G.block<1, 3>(i, kPlatform).dot(platform_velocity) / G(i, kArms + i);
  return v;
}

Vec6 velocity_from_angles(const Model& model, const Vec6& q, const Vec3& phi_rate) {
  Vec6 v;
  v.head<3>() = task_jacobian(model, q) * phi_rate;
  v.tail<3>() = phi_rate;
  return v;
}

}  // namespace deltasim
