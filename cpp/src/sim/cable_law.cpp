#include "cdpr/sim/cable_law.hpp"

namespace cdpr {

Status cable_rest_lengths(const Robot& robot, const VecX& lengths, const VecX& tensions, VecX& l0) {
  const int m = robot.n_cables();
  if (lengths.size() != m || tensions.size() != m || !all_finite(lengths) || !all_finite(tensions))
    return Status::InvalidInput;
  for (int i = 0; i < m; ++i)
    if (!(robot.ES()(i) + tensions(i) > 0.0)) return Status::InvalidInput;
  l0.resize(m);
  for (int i = 0; i < m; ++i)
    l0(i) = cable_rest_length(robot.ES()(i), robot.l_extra()(i), lengths(i), tensions(i), robot.frame_compliance()(i));
  return Status::Ok;
}

void cable_stiffness(const Robot& robot, const Eigen::Ref<const VecX>& l0, Eigen::Ref<VecX> stiffness) {
  for (Eigen::Index i = 0; i < l0.size(); ++i)
    stiffness(i) = series_stiffness(cable_stiffness(robot.ES()(i), l0(i), robot.l_extra()(i)), robot.frame_compliance()(i));
}

void cable_damping(const Robot& robot, double damping_ratio, const Eigen::Ref<const VecX>& stiffness,
                   Eigen::Ref<VecX> damping) {
  const double factor = cable_damping_factor(damping_ratio, robot.mass());
  for (Eigen::Index i = 0; i < stiffness.size(); ++i) damping(i) = cable_damping(factor, stiffness(i));
}

}  // namespace cdpr
