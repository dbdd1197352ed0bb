// K against a central finite-difference Jacobian of the elastic cable wrench at fixed unstrained
// lengths: t_i(X) = t_i + k_i (l_i(X) - l_i(X_ref)), with k_i frozen at the reference pose, and
// K = -d(W t + w_g)/dX, perturbing X by a screw (R <- exp([dphi]x) R).
#include <random>

#include "alloc_counter.hpp"
#include "cdpr/kinematics/stiffness.hpp"
#include "harness.hpp"
#include "test_robots.hpp"

using namespace cdpr;

namespace {

Vec6 elastic_wrench(const Robot& robot, const Pose& pose, const Geometry& ref, const VecX& t_ref) {
  Geometry g(robot);
  update_geometry(robot, pose, g);
  const VecX t = t_ref + ref.k.cwiseProduct(g.l - ref.l);
  return g.W6 * t + g.wg6;
}

Mat6 finite_difference_stiffness(const Robot& robot, const Geometry& ref, const VecX& t, double h) {
  Mat6 K;
  for (int j = 0; j < 6; ++j) {
    Pose plus = ref.pose, minus = ref.pose;
    apply_screw(h * Vec6::Unit(j), plus);
    apply_screw(-h * Vec6::Unit(j), minus);
    K.col(j) = -(elastic_wrench(robot, plus, ref, t) - elastic_wrench(robot, minus, ref, t)) / (2.0 * h);
  }
  return K;
}

}  // namespace

TEST_CASE("stiffness: K_p + K_a + K_g equals the finite-difference Jacobian (rotated poses, random t)") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> T(10.0, 200.0);
  for (auto desc : {cdpr_test::rowc_description(), cdpr_test::rowc_offset_description()}) {
    const Robot robot(desc);
    Geometry g(robot);
    for (int k = 0; k < 50; ++k) {
      const VecN q = cdpr_test::random_pose_near(robot.home_pose(), rng, 0.3, 0.4);
      CHECK(update_geometry(robot, q, g) == Status::Ok);
      VecX t(8);
      for (int i = 0; i < 8; ++i) t(i) = T(rng);
      MatN K;
      stiffness(robot, g, t, K);
      const Mat6 K_fd = finite_difference_stiffness(robot, g, t, 1e-5);
      const double rel = (Mat6(K) - K_fd).norm() / K_fd.norm();
      if (!(rel < 1e-8)) std::printf("    relative error %.3g\n", rel);
      CHECK(rel < 1e-8);
    }
  }
}

TEST_CASE("stiffness: the closed-form sums equal the per-cable matrices summed (K_a, K_p + K_a, W W^T + K_a)") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> T(-50.0, 200.0);  // any weights: SOTDA sums N's columns
  for (auto desc : {cdpr_test::rowc_description(), cdpr_test::rowc_offset_description()}) {
    const Robot robot(desc);
    Geometry g(robot);
    for (int k = 0; k < 20; ++k) {
      update_geometry(robot, cdpr_test::random_pose_near(robot.home_pose(), rng, 0.3, 0.4), g);
      VecX t(8);
      for (int i = 0; i < 8; ++i) t(i) = T(rng);
      Mat6 expected = Mat6::Zero(), A, Ka, Kp, Kc;
      for (int i = 0; i < 8; ++i) {
        active_stiffness_of_cable(g, i, A);
        expected += t(i) * A;
      }
      active_stiffness(g, t, Ka);
      passive_stiffness(g, Kp);
      cable_stiffness(g, t, Kc);
      CHECK((Ka - expected).norm() < 1e-13 * expected.norm());
      CHECK((Kc - (Kp + expected)).norm() < 1e-13 * (Kp + expected).norm());
      Mat6 H;
      length_hessian(g, t, H);
      const Mat6 WWt = g.W6 * g.W6.transpose();
      CHECK((H - (WWt + expected)).norm() < 1e-13 * (WWt + expected).norm());
    }
  }
}

TEST_CASE("stiffness: antisymmetric part is (1/2)[[0,0],[0,[m_c]x]] and K_g vanishes for com at P") {
  const Robot robot(cdpr_test::rowc_description());
  Geometry g(robot);
  std::mt19937 rng(8);
  const VecN q = cdpr_test::random_pose_near(robot.home_pose(), rng, 0.2, 0.3);
  update_geometry(robot, q, g);
  const VecX t = VecX::LinSpaced(8, 20.0, 180.0);
  Mat6 Ka, Kg;
  active_stiffness(g, t, Ka);
  gravity_stiffness(robot, g, Kg);
  CHECK(Kg.norm() == 0.0);
  Vec3 mc = Vec3::Zero();
  for (int i = 0; i < 8; ++i) mc += t(i) * g.b.col(i).cross(g.u.col(i));
  Mat6 expected = Mat6::Zero();
  expected.bottomRightCorner<3, 3>() = 0.5 * skew(mc);
  CHECK((0.5 * (Ka - Ka.transpose()) - expected).norm() < 1e-12 * Ka.norm());
  CHECK(mc.norm() > 1.0);  // the case is not trivially symmetric
}

TEST_CASE("stiffness: allocation-free") {
  const Robot robot(cdpr_test::rowc_description());
  Geometry g(robot);
  update_geometry(robot, robot.home_pose(), g);
  const VecX t = VecX::Constant(8, 100.0);
  MatN K;
  stiffness(robot, g, t, K);
  cdpr_test::AllocationScope scope;
  stiffness(robot, g, t, K);
  CHECK(scope.count() == 0);
}
