#include "cdpr/sim/path_check.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "cdpr/sim/platform.hpp"

namespace cdpr {

namespace {

// The ticks of the samples: every `stride` ticks from the first, and the last.
Eigen::VectorXi sample_ticks(Eigen::Index ticks, int stride) {
  const Eigen::Index regular = (ticks - 1) / stride + 1;
  const bool last_extra = (ticks - 1) % stride != 0;
  Eigen::VectorXi out(regular + (last_extra ? 1 : 0));
  for (Eigen::Index k = 0; k < regular; ++k) out(k) = static_cast<int>(k * stride);
  if (last_extra) out(regular) = static_cast<int>(ticks - 1);
  return out;
}

// The plant's state at a pose moving with a twist (pattern coordinates): [p, q, v, w, 0, 0].
VecX resting_state(const Robot& robot, const Pose& P, const Vec6& twist) {
  VecX x = VecX::Zero(13 + 2 * robot.n_cables());
  x.segment<3>(0) = P.p;
  x.segment<4>(3) = quaternion_from_rotation(P.R);
  x.segment<6>(7) = twist;
  return x;
}

// The robot with t_max capped at what its winches give (t_min is at most that).
std::unique_ptr<Robot> capped_robot(const Robot& robot, double cap) {
  RobotDescription d = robot.description();
  d.t_max = d.t_max.cwiseMin(cap);
  return std::make_unique<Robot>(d);
}

}  // namespace

Status check_path(const Robot& robot, const VecX& time, const Simulation::Columns& pose_d,
                  const Simulation::Columns& twist_d, const Simulation::Columns& twist_rate_d,
                  const ExternalWrench& w_e, double period, PathCheck& out) {
  const int n = robot.dof();
  const Eigen::Index ticks = pose_d.cols();
  const MotionPattern pattern = robot.pattern();
  auto invalid = [&](const char* why) {
    out.message = why;
    return out.status = Status::InvalidInput;
  };
  if (ticks < 1 || time.size() != ticks || pose_d.rows() != n || twist_d.rows() != n || twist_rate_d.rows() != n ||
      twist_d.cols() != ticks || twist_rate_d.cols() != ticks)
    return invalid("invalid input: the path check needs one time, pose, twist and twist rate (n rows) per tick");
  if (!all_finite(time) || !pose_d.allFinite() || !twist_d.allFinite() || !twist_rate_d.allFinite())
    return invalid("invalid input: the trajectory has a non-finite value");
  if (!(period > 0.0) || !std::isfinite(period)) return invalid("invalid input: period must be a finite time > 0");
  const double spacing = ticks > 1 ? time(1) - time(0) : 0.0;
  out.stride = spacing > 0.0 ? std::max(1, static_cast<int>(std::lround(period / spacing))) : 1;
  out.ticks = sample_ticks(ticks, out.stride);
  const Eigen::Index samples = out.ticks.size();
  out.time.resize(samples);
  out.infeasible.setZero(samples);
  out.beyond_winches.setZero(samples);
  out.first_infeasible = -1;
  out.first_message = kNoMessage;
  out.winch_tension = max_tension(robot.winch());

  // The wrench the TDA must balance at each sample: W t = M a + b - w_e - w_g, so M a + b - w_e
  // stands for -w_e.
  MatX w_tda(n, samples);
  const bool constant = w_e.kind == ExternalWrench::Kind::None || w_e.kind == ExternalWrench::Kind::Constant;
  Vec6 external = Vec6::Zero();
  for (Eigen::Index j = 0; j < samples; ++j) {
    const Eigen::Index k = out.ticks(j);
    out.time(j) = time(k);
    const Pose P = pose_from_coordinates(pattern, pose_d.col(k));
    const Vec6 w = screw_from_coordinates(pattern, twist_d.col(k));
    const Vec6 a = screw_from_coordinates(pattern, twist_rate_d.col(k));
    if (j == 0 || !constant) external = w_e.at(time(k), resting_state(robot, P, w), P.R);
    if (!all_finite(external)) return invalid("invalid input: the external wrench is not finite at a sample");
    const Vec6 needed = platform_wrench(robot, P.R, a.head<3>(), a.tail<3>(), w.tail<3>());
    w_tda.col(j) = coordinates_from_screw(pattern, external - needed);
  }

  const TdaMethod method = robot.redundancy() >= 1 ? TdaMethod::Qp : TdaMethod::Barycenter;
  const TdaSettings settings;
  TdaResult result(robot.n_cables());
  TensionDistribution tda(robot);
  for (Eigen::Index j = 0; j < samples; ++j) {
    if (tda.solve(method, pose_d.col(out.ticks(j)), w_tda.col(j), settings, result) == Status::Ok) continue;
    out.infeasible(j) = 1;
    if (out.first_infeasible < 0) {
      out.first_infeasible = static_cast<int>(j);
      out.first_message = result.message;
    }
  }
  if (robot.t_max().maxCoeff() > out.winch_tension) {
    if (robot.t_min().maxCoeff() > out.winch_tension) {
      out.beyond_winches.setOnes();
    } else {
      const std::unique_ptr<Robot> capped = capped_robot(robot, out.winch_tension);
      TensionDistribution limited(*capped);
      for (Eigen::Index j = 0; j < samples; ++j)
        if (!out.infeasible(j))
          out.beyond_winches(j) = limited.solve(method, pose_d.col(out.ticks(j)), w_tda.col(j), settings, result) !=
                                  Status::Ok;
    }
  }
  out.message = kNoMessage;
  return out.status = Status::Ok;
}

}  // namespace cdpr
