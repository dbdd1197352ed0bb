// Tensions for a small robot built in code, with the installed cdpr core: a 1 kg point mass
// (pattern 3T) in a 2 m cube, held by four cables from the top corners and one from the floor's
// centre (5 cables, 3 degrees of freedom: a 2-dimensional set of tensions), pushed by 2 N along y.
#include <cstdio>

#include <cdpr/tda/tension_distribution.hpp>

int main() {
  cdpr::RobotDescription d;
  d.name = "cube5";
  d.pattern = cdpr::MotionPattern::Point3T;
  d.exit_points.resize(3, 5);
  d.exit_points << 0.0, 2.0, 2.0, 0.0, 1.0,  // x
      0.0, 0.0, 2.0, 2.0, 1.0,               // y
      2.0, 2.0, 2.0, 2.0, 0.0;               // z
  d.anchor_points = cdpr::Mat3X::Zero(3, 5);  // a point mass: every cable is attached at P
  d.t_min = cdpr::VecX::Constant(5, 5.0);     // N
  d.t_max = cdpr::VecX::Constant(5, 100.0);   // N
  d.ES = cdpr::VecX::Constant(5, 5e4);        // N
  d.l_extra = cdpr::VecX::Zero(5);
  d.mass = 1.0;
  d.home_pose = cdpr::Vec3(1.0, 1.0, 1.0);
  const cdpr::Robot robot(d);  // checks the description; throws std::invalid_argument naming a field

  // Set-up (allocates once); solve() then neither allocates nor throws.
  cdpr::TensionDistribution tda(robot);
  cdpr::TdaSettings settings;  // every method's defaults, but SOTDA's: the stiffest against a push along y
  settings.sotda.nu = 0.9;
  settings.sotda.small_wrench = cdpr::Vec3(0.0, 1.0, 0.0);
  cdpr::TdaResult result(robot.n_cables());
  const cdpr::VecN w_e = cdpr::Vec3(0.0, 2.0, 0.0);  // the external wrench on the platform (N)

  for (cdpr::TdaMethod method : {cdpr::TdaMethod::Barycenter, cdpr::TdaMethod::Sotda}) {
    const cdpr::Status status = tda.solve(method, robot.home_pose(), w_e, settings, result);
    if (status != cdpr::Status::Ok) {
      std::printf("%s: %s\n", cdpr::to_string(method), result.message);
      return 1;
    }
    std::printf("%s:", cdpr::to_string(method));
    for (int i = 0; i < result.tensions.size(); ++i) std::printf(" %.17g", result.tensions(i));
    std::printf("\n");
  }
  return 0;
}
