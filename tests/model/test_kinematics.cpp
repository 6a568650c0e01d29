// Kinematics: FK/IK round trips, the constraint Jacobian and bias against finite differences,
// the task Jacobian against differentiated FK, and the singularity measures.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "deltasim/model/kinematics.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::report_model;

TEST(Kinematics, HomePoseMatchesReferenceFigure) {
  const Model m = report_model(Variant::lumped);
  const auto p = forward_kinematics(m, Vec3(0.5, 0.5, 0.5));
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x(), 0.0, 1e-15);
  EXPECT_NEAR(p->y(), 0.0, 1e-15);
  EXPECT_NEAR(p->z(), -0.5876827158, 1e-10);  // MODEL.md reference figure
}

TEST(Kinematics, ForwardThenInverseRoundTripsOverTheWorkspace) {
  const Model m = report_model(Variant::lumped);
  int checked = 0;
  for (double a = -0.4; a <= 1.3; a += 0.17)
    for (double b = -0.4; b <= 1.3; b += 0.17)
      for (double c = -0.4; c <= 1.3; c += 0.17) {
        const Vec3 phi(a, b, c);
        const auto p = forward_kinematics(m, phi);
        if (!p) continue;
        const Vec6 q = (Vec6() << *p, phi).finished();
        EXPECT_LT(constraint(m, q).cwiseAbs().maxCoeff(), 1e-14);
        // The chosen branch lies below the plane through the three elbows.
        const Vec3 B1 = elbow_position(m, 0, a), B2 = elbow_position(m, 1, b), B3 = elbow_position(m, 2, c);
        Vec3 up = (B2 - B1).cross(B3 - B1);
        if (up.z() < 0) up = -up;
        EXPECT_LT((*p - B1).dot(up), 0.0) << "platform above the elbows at " << phi.transpose();
        const auto back = inverse_kinematics(m, *p);
        ASSERT_TRUE(back);
        EXPECT_LT((*back - phi).cwiseAbs().maxCoeff(), 1e-9) << phi.transpose();
        ++checked;
      }
  EXPECT_GT(checked, 500);
}

TEST(Kinematics, InverseThenForwardRoundTripsOnAPlatformGrid) {
  const Model m = report_model(Variant::lumped);
  int checked = 0;
  for (double x = -0.3; x <= 0.3; x += 0.05)
    for (double y = -0.3; y <= 0.3; y += 0.05)
      for (double z = -0.9; z <= -0.3; z += 0.05) {
        const Vec3 p(x, y, z);
        const auto phi = inverse_kinematics(m, p);
        if (!phi) continue;
        const auto back = forward_kinematics(m, *phi);
        ASSERT_TRUE(back);
        EXPECT_LT((*back - p).norm(), 1e-10) << p.transpose();
        ++checked;
      }
  EXPECT_GT(checked, 1000);
}

TEST(Kinematics, UnreachablePointsAreRejected) {
  const Model m = report_model(Variant::lumped);
  EXPECT_FALSE(inverse_kinematics(m, Vec3(0, 0, -1.2)));  // beyond L1 + L2
  EXPECT_FALSE(inverse_kinematics(m, Vec3(0.9, 0, -0.3)));
  EXPECT_FALSE(forward_kinematics(m, Vec3(0.0, 0.0, 3.0)));  // elbows too far apart for L2
}

TEST(Kinematics, ConstraintJacobianMatchesFiniteDifferences) {
  const Model m = report_model(Variant::lumped);
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec6 q = test::random_pose(m, rng) + test::random_vector6(rng, 0.01);  // off the manifold too
    const Mat36 G = constraint_jacobian(m, q);
    for (int j = 0; j < 6; ++j) {
      const double h = 1e-6;
      Vec6 qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const Vec3 fd = (constraint(m, qp) - constraint(m, qm)) / (2 * h);
      EXPECT_LT((G.col(j) - fd).norm(), 1e-8) << "column " << j;
    }
  }
}

TEST(Kinematics, ConstraintBiasIsTheTimeDerivativeOfG) {
  // (dG/dt) v = d/ds [G(q + s v) v] at s = 0.
  const Model m = report_model(Variant::lumped);
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec6 q = test::random_pose(m, rng);
    const Vec6 v = test::random_vector6(rng, 2.0);
    const double h = 1e-6;
    const Vec3 fd = (constraint_jacobian(m, q + h * v) * v - constraint_jacobian(m, q - h * v) * v) / (2 * h);
    EXPECT_LT((constraint_bias(m, q, v) - fd).norm(), 1e-7 * (1 + fd.norm()));
  }
}

TEST(Kinematics, TaskJacobianIsTheDerivativeOfForwardKinematics) {
  const Model m = report_model(Variant::lumped);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const Vec6 q = test::random_pose(m, rng);
    const Vec3 phi = q.tail<3>();
    const Mat3 J = task_jacobian(m, q);
    for (int j = 0; j < 3; ++j) {
      const double h = 1e-6;
      Vec3 a = phi, b = phi;
      a[j] += h;
      b[j] -= h;
      const Vec3 fd = (*forward_kinematics(m, a) - *forward_kinematics(m, b)) / (2 * h);
      EXPECT_LT((J.col(j) - fd).norm(), 1e-7);
    }
  }
}

TEST(Kinematics, VelocitiesFromEitherSideSatisfyTheVelocityConstraint) {
  const Model m = report_model(Variant::lumped);
  std::mt19937 rng(4);
  const Vec6 q = test::random_pose(m, rng);
  const Vec6 a = velocity_from_platform(m, q, Vec3(0.2, 0.1, -0.3));
  const Vec6 b = velocity_from_angles(m, q, Vec3(1.0, -2.0, 0.5));
  EXPECT_LT((constraint_jacobian(m, q) * a).norm(), 1e-13);
  EXPECT_LT((constraint_jacobian(m, q) * b).norm(), 1e-13);
  EXPECT_LT((velocity_from_angles(m, q, a.tail<3>()) - a).norm(), 1e-12);
}

TEST(Kinematics, SingularityMeasuresVanishAtSingularPoses) {
  const Model m = report_model(Variant::lumped);
  const SingularityMeasures home = singularity_measures(m, *pose_from_angles(m, Vec3(0.5, 0.5, 0.5)));
  EXPECT_GT(home.serial.minCoeff(), 0.5);
  EXPECT_GT(home.parallel, 0.5);
  // Serial: arm 1 and forearm 1 aligned (fully stretched), platform placed on that line.
  const double phi = 0.7;
  const Vec3 B = elbow_position(m, 0, phi);
  const Vec3 dir = (B - Vec3(m.chains[0].r, 0, 0)).normalized();
  Vec6 q;
  q << B + m.chains[0].L2 * dir, phi, 0, 0;
  EXPECT_NEAR(singularity_measures(m, q).serial[0], 0.0, 1e-12);
  // Parallel: all forearms horizontal-radial and coplanar (platform in the elbows' plane).
  const auto flat = pose_from_angles(m, Vec3(0.3, 0.3, 0.3));
  Vec6 qf = *flat;
  qf[2] = -m.chains[0].L1 * std::sin(0.3);  // move p into the plane of the elbows
  EXPECT_NEAR(singularity_measures(m, qf).parallel, 0.0, 1e-12);
}

}  // namespace
}  // namespace deltasim
