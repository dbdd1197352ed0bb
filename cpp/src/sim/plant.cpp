#include "cdpr/sim/plant.hpp"

#include "cdpr/kinematics/cable_kernel.hpp"
#include "cdpr/sim/cable_law.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cdpr {

namespace {

// Offsets of the state blocks (plant.hpp).
constexpr int kP = 0, kQ = 3, kV = 7, kW = 10, kTheta = 13;

// R(q / |q|) of the quaternion stored at x[3:7] (inside an RK4 stage it is not exactly unit).
Mat3 rotation_of_state(const VecX& x) { return rotation_from_quaternion(x(kQ), x(kQ + 1), x(kQ + 2), x(kQ + 3)); }

}  // namespace

Plant::Plant(const Robot& robot, const PlantParameters& parameters)
    : robot_(robot), p_(parameters), g_(robot) {
  const int m = robot.n_cables();
  const WinchParameters& w = robot.winch();  // validated by the Robot
  if (!(p_.damping_ratio >= 0.0) || !std::isfinite(p_.damping_ratio))
    throw std::invalid_argument("PlantParameters: damping_ratio must be a finite number >= 0");
  command_.setZero(m);
  J_ = w.drum_inertia + w.gear_ratio * w.gear_ratio * w.rotor_inertia;
  if (!(J_ > 0.0) && !p_.winches_locked)
    throw std::invalid_argument("PlantParameters: winch inertia J_drum + G^2 J_rotor must be > 0");
  // Per-cable arrays padded to an even length; a padding cable has E S = 0 (no tension).
  Cables& c = cables_;
  const int m2 = m + (m % 2);
  for (Eigen::ArrayXd* a : {&c.ax, &c.ay, &c.az, &c.bpx, &c.bpy, &c.bpz, &c.ES, &c.l_extra, &c.l0_ref, &c.theta,
                            &c.theta_dot, &c.l, &c.l0, &c.t, &c.compliance})
    a->setOnes(m2);
  c.compliance.head(m) = robot.frame_compliance().array();
  c.ax.head(m) = robot.exit_points().row(0).transpose().array();
  c.ay.head(m) = robot.exit_points().row(1).transpose().array();
  c.az.head(m) = robot.exit_points().row(2).transpose().array();
  c.bpx.head(m) = robot.anchor_points().row(0).transpose().array();
  c.bpy.head(m) = robot.anchor_points().row(1).transpose().array();
  c.bpz.head(m) = robot.anchor_points().row(2).transpose().array();
  c.bpx.tail(m2 - m).setZero();
  c.bpy.tail(m2 - m).setZero();
  c.bpz.tail(m2 - m).setZero();
  c.ES.head(m) = robot.ES().array();
  c.ES.tail(m2 - m).setZero();
  c.l_extra.head(m) = robot.l_extra().array();
  c.theta.setZero();
  c.theta_dot.setZero();
  // The pattern's coordinates move; the others (out-of-plane, or every rotation of a point mass)
  // are frozen: their rows and columns of M are replaced by the identity with a zero right-hand side.
  mask_ = pattern_mask(robot.pattern());
  // M(R) = T M^p T^T with T = diag(R, R) and M^p = M(I) (platform.hpp), so M(R)^-1 = T (M^p)^-1 T^T:
  // one inverse at set-up. The frozen coordinates' mask commutes with T for every pattern (3R3T:
  // none frozen; 1R2T: R about y keeps y and the x-z plane; 3T, 2T: R = I), so the masked inverse
  // transforms the same way.
  Mat6 M;
  platform_mass_matrix(robot, Mat3::Identity(), M);
  mask_frozen(mask_, 1.0, M);
  const Eigen::LLT<Mat6> llt(M);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("Plant: the platform mass matrix is not positive definite on the pattern's "
                                "coordinates (mass > 0 and, for rotations, a positive definite inertia are needed)");
  M_inv_p_ = llt.solve(Mat6::Identity());
  damping_factor_ = cable_damping_factor(p_.damping_ratio, robot.mass());
  // Default reference: the cable lengths at the home pose (every cable taut at zero tension).
  update_geometry(robot, robot.home_pose(), g_);
  l0_ref_ = g_.l;
  cables_.l0_ref.head(m) = l0_ref_.array();
}

void Plant::set_cable_snapped(int i, bool snapped) {
  if (i < 0 || i >= robot_.n_cables()) return;
  cables_.ES(i) = snapped ? 0.0 : robot_.ES()(i);  // k_i = E S / (l0_i + l_extra,i) = 0: no tension
}

Status Plant::set_l0_ref(const VecX& l0_ref) {
  if (l0_ref.size() != robot_.n_cables() || !l0_ref.allFinite() || (l0_ref.array() <= 0.0).any())
    return Status::InvalidInput;
  l0_ref_ = l0_ref;
  cables_.l0_ref.head(l0_ref.size()) = l0_ref_.array();
  return Status::Ok;
}

Status Plant::initial_state(const VecN& pose, const VecX& tensions, VecX& x) {
  const int m = robot_.n_cables();
  if (pose.size() != robot_.dof() || !pose.allFinite() || tensions.size() != m || !tensions.allFinite())
    return Status::InvalidInput;
  const Pose P = pose_from_coordinates(robot_.pattern(), pose);
  Status s = update_geometry(robot_, P, g_);
  if (s != Status::Ok) return s;
  s = cable_rest_lengths(robot_, g_.l, tensions, l0_ref_);  // theta = 0: l0_i = l0_ref_i
  if (s != Status::Ok) return s;
  cables_.ES.head(m) = robot_.ES().array();  // every cable intact
  cables_.l0_ref.head(m) = l0_ref_.array();
  x.setZero(state_size());
  x.segment<3>(kP) = P.p;
  x.segment<4>(kQ) = quaternion_from_rotation(P.R);
  return Status::Ok;
}

void Plant::unstrained_lengths(const VecX& x, VecX& l0) const {
  const int m = robot_.n_cables();
  l0.resize(m);
  l0 = l0_ref_ - robot_.winch().drum_radius * x.segment(kTheta, m);  // l0_i = l0_ref_i - r theta_i
}

Vec6 Plant::evaluate_cables(const VecX& x, const Mat3& R) {
  using A2 = Eigen::Array2d;  // two cables at a time, in SIMD registers (the arrays are padded)
  using In = Eigen::Map<const A2>;
  using Out = Eigen::Map<A2>;
  const int m = robot_.n_cables();
  Cables& c = cables_;
  const int m2 = static_cast<int>(c.ax.size());
  const double r = robot_.winch().drum_radius;
  const double rd = p_.winches_locked ? 0.0 : r;  // a locked drum does not turn
  const double* theta = x.data() + kTheta;  // an odd count reads padded copies
  const double* theta_dot = theta + m;
  if (m2 != m) {
    c.theta.head(m) = x.segment(kTheta, m).array();
    c.theta_dot.head(m) = x.segment(kTheta + m, m).array();
    theta = c.theta.data();
    theta_dot = c.theta_dot.data();
  }
  // Every input in a local (pointers, broadcast scalars): the loop's stores cannot alias them, so
  // they stay in registers instead of being reloaded for each pair.
  auto bcast = [](double value) { return A2::Constant(value); };
  const CableFrame frame(R, x(kP), x(kP + 1), x(kP + 2));
  const A2 v0 = bcast(x(kV)), v1 = bcast(x(kV + 1)), v2 = bcast(x(kV + 2));
  const Vec3 w = x.segment<3>(kW).cwiseProduct(mask_.tail<3>());  // frozen rotations do not move cables
  const A2 w0 = bcast(w(0)), w1 = bcast(w(1)), w2 = bcast(w(2));
  const double damping = damping_factor_;
  const double *ax = c.ax.data(), *ay = c.ay.data(), *az = c.az.data(), *bpx = c.bpx.data(), *bpy = c.bpy.data(),
               *bpz = c.bpz.data(), *ES = c.ES.data(), *l_extra = c.l_extra.data(), *l0_ref = c.l0_ref.data(),
               *compliance = c.compliance.data();
  double *l_out = c.l.data(), *l0_out = c.l0.data(), *t_out = c.t.data();
  A2 F0 = A2::Zero(), F1 = A2::Zero(), F2 = A2::Zero(), M0 = A2::Zero(), M1 = A2::Zero(), M2 = A2::Zero();
  for (int i = 0; i < m2; i += 2) {
    // b_i, L_i, l_i, u_i, c_i = b_i x u_i (cable_kernel.hpp). A cable shorter than 1e-12 m is
    // slack (l0_i > 0), so its u_i never pulls.
    CablePair cp = cable_pair(frame, In(ax + i), In(ay + i), In(az + i), In(bpx + i), In(bpy + i),
                              In(bpz + i), [](const A2&, A2&) {});
    if (robot_.has_pulleys()) route_over_pulleys(i, cp);
    const A2 &l = cp.l, &u0 = cp.u0, &u1 = cp.u1, &u2 = cp.u2, &c0 = cp.c0, &c1 = cp.c1, &c2 = cp.c2;
    const A2 l0 = In(l0_ref + i) - r * In(theta + i);  // l0_i = l0_ref_i - r theta_i
    // de_i/dt = dl_i/dt + r theta_dot_i, dl_i/dt = -u_i . (v + w x b_i) = -(u_i . v + c_i . w)
    // (the speed of B_i along u_i; W's column [u_i; c_i] dotted with the twist)
    const A2 e_dot = rd * In(theta_dot + i) - ((u0 * v0 + u1 * v1 + u2 * v2) + (c0 * w0 + c1 * w1 + c2 * w2));
    A2 k = cable_stiffness<A2>(In(ES + i), l0, In(l_extra + i));
    if (robot_.has_frame_compliance()) k = series_stiffness(k, In(compliance + i));
    const A2 e = l - l0;  // e_i = l_i - l0_i
    // A NaN state gives a NaN tension, which the simulator reports as NotConverged.
    const A2 t = cable_tension<A2>(k, cable_damping<A2>(damping, k), e, e_dot);
    Out(l_out + i) = l;
    Out(l0_out + i) = l0;
    Out(t_out + i) = t;
    F0 += t * u0;  // W t = sum t_i [u_i; b_i x u_i]
    F1 += t * u1;
    F2 += t * u2;
    M0 += t * c0;
    M1 += t * c1;
    M2 += t * c2;
  }
  Vec6 wrench;
  wrench << F0.sum(), F1.sum(), F2.sum(), M0.sum(), M1.sum(), M2.sum();
  return wrench;
}

void Plant::route_over_pulleys(int i, CablePair& cp) const {
  // Each lane's cable over its pulley (model/pulley.hpp): l_i = r_p beta_i + |T_i B_i|, u_i and
  // c_i = b_i x u_i of the free segment. A route that does not exist gives the cable a NaN length,
  // which the simulator reports as NotConverged (the platform has reached a pulley's singularity).
  const int m = robot_.n_cables();
  PulleyRoute route;
  for (int lane = 0; lane < 2 && i + lane < m; ++lane) {
    const int c = i + lane;
    const double radius = robot_.pulley_radius()(c);
    if (!(radius > 0.0)) continue;
    const Vec3 a = robot_.exit_points().col(c);
    const Vec3 b(cp.b0(lane), cp.b1(lane), cp.b2(lane));
    const Vec3 B = a - Vec3(cp.L0(lane), cp.L1(lane), cp.L2(lane));
    if (route_over_pulley(a, robot_.pulley_axis().col(c), radius, B, route) != Status::Ok) {
      cp.l(lane) = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const Vec3 bu = b.cross(route.u);
    cp.l(lane) = route.length;
    cp.u0(lane) = route.u(0), cp.u1(lane) = route.u(1), cp.u2(lane) = route.u(2);
    cp.c0(lane) = bu(0), cp.c1(lane) = bu(1), cp.c2(lane) = bu(2);
  }
}

void applied_torques(const WinchParameters& w, const VecX& tau, const Eigen::Ref<const VecX>& theta_dot,
                     VecX& applied) {
  const Eigen::Index m = theta_dot.size();
  applied.resize(m);
  for (Eigen::Index i = 0; i < m; ++i)  // a wrong-sized command gives no torque
    applied(i) = speed_limited_torque(tau.size() == m ? saturated_torque(tau(i), w.torque_limit) : 0.0, theta_dot(i), w);
}

void Plant::applied_torques(const VecX& x, const VecX& tau, VecX& applied) const {
  const int m = robot_.n_cables();
  cdpr::applied_torques(robot_.winch(), tau, x.segment(kTheta + m, m), applied);
}

void Plant::set_command(const VecX& tau) {
  const int m = robot_.n_cables();
  if (tau.size() != m) {  // a wrong-sized command gives no torque
    command_.setZero();
    return;
  }
  for (int i = 0; i < m; ++i) command_(i) = saturated_torque(tau(i), robot_.winch().torque_limit);
}

void Plant::derivatives(const VecX& x, const VecX& tau, const Vec6& w_e, VecX& dx) {
  set_command(tau);
  derivatives(x, w_e, dx);
}

void Plant::cable_tensions(const VecX& x, VecX& t) {
  evaluate_cables(x, rotation_of_state(x));
  t = cables_.t.head(robot_.n_cables()).matrix();
}

void Plant::derivatives(const VecX& x, const Vec6& w_e, VecX& dx) {
  const int m = robot_.n_cables();
  if (dx.size() != state_size()) dx.resize(state_size());
  const Mat3 R = rotation_of_state(x);
  const Vec6 Wt = evaluate_cables(x, R);
  // Only the pattern's rotations turn the platform (point masses: none; planar: about y only).
  const Vec3 w = x.segment<3>(kW).cwiseProduct(mask_.tail<3>());

  // Platform: M [a; alpha] = W t + w_e + w_g - b, frozen coordinates removed, solved as
  // [a; alpha] = T (M^p)^-1 T^T rhs (constructor), in F_p (a^p = R^T a, ...): b^p is Newton-Euler
  // at zero acceleration with w, c, I in F_p (platform.hpp), w_g^p = [m g^p; c x m g^p].
  const Mat3 Rt = R.transpose();  // formed once: a product with it is then a sum of its columns
  const Vec3 w_p = Rt * w, mg_p = robot_.mass() * (Rt * robot_.gravity());
  const Vec6 rhs = Wt + w_e;
  const Vec6 b_p = platform_wrench_in_platform_frame(robot_, Vec3::Zero(), Vec3::Zero(), w_p);
  Vec6 rhs_p, acc_p;
  rhs_p << Rt * rhs.head<3>() + mg_p - b_p.head<3>(), Rt * rhs.tail<3>() + robot_.com().cross(mg_p) - b_p.tail<3>();
  // Frozen coordinates: mask in F_p (the same as in F_b, constructor).
  acc_p.noalias() = M_inv_p_ * rhs_p.cwiseProduct(mask_);

  dx.segment<3>(kP) = x.segment<3>(kV);
  // q_dot = 1/2 [0; w] (x) q  (w in F_b, so the product is on the left): with q = (s, u),
  // [0; w] (x) q = (-w.u, s w + w x u).
  const double s = x(kQ);
  const Vec3 u = x.segment<3>(kQ + 1);
  dx(kQ) = -0.5 * w.dot(u);
  dx.segment<3>(kQ + 1) = 0.5 * (s * w + w.cross(u));
  dx.segment<3>(kV) = (R * acc_p.head<3>()).cwiseProduct(mask_.head<3>());
  dx.segment<3>(kW) = (R * acc_p.tail<3>()).cwiseProduct(mask_.tail<3>());

  // Winches.
  if (p_.winches_locked) {
    dx.segment(kTheta, 2 * m).setZero();
    return;
  }
  // J theta_ddot = G tau - r t - b theta_dot - tau_c tanh(theta_dot / omega_c)
  const WinchParameters& wp = robot_.winch();
  const double* rate = x.data() + kTheta + m;
  double* acc = dx.data() + kTheta + m;
  const double* cmd = command_.data();
  const double* t = cables_.t.data();
  const double G = wp.gear_ratio, r = wp.drum_radius, b = wp.viscous_friction, inv_J = 1.0 / J_;
  const WinchParameters limits = wp;  // a local copy: no store in the loop can change it, so it vectorises
  for (int i = 0; i < m; ++i)
    acc[i] = (G * speed_limited_torque(cmd[i], rate[i], limits) - r * t[i] - b * rate[i]) * inv_J;
  if (wp.coulomb_friction != 0.0)
    for (int i = 0; i < m; ++i) acc[i] -= wp.coulomb_friction * std::tanh(rate[i] / wp.coulomb_smoothing) * inv_J;
  dx.segment(kTheta, m) = x.segment(kTheta + m, m);  // d theta / dt = theta_dot
}

Pose Plant::pose(const VecX& x) const {
  Pose P;
  P.p = x.segment<3>(kP);
  P.R = rotation_of_state(x);
  return P;
}

double Plant::energy(const VecX& x) {
  const int m = robot_.n_cables();
  evaluate_cables(x, rotation_of_state(x));
  const Pose P = pose(x);
  double E = platform_kinetic_energy(robot_, P.R, x.segment<3>(kV), x.segment<3>(kW).cwiseProduct(mask_.tail<3>()));
  E -= robot_.mass() * robot_.gravity().dot(P.p + P.R * robot_.com());  // -m g.(p + c)
  for (int i = 0; i < m; ++i) {
    const double e = cables_.l(i) - cables_.l0(i);
    if (e > 0.0) E += 0.5 * cable_stiffness(cables_.ES(i), cables_.l0(i), robot_.l_extra()(i)) * e * e;  // 1/2 k e^2
    if (!p_.winches_locked) E += 0.5 * J_ * x(kTheta + m + i) * x(kTheta + m + i);
  }
  return E;
}

PlantStepper::PlantStepper(Plant& plant) : plant_(plant) {
  const int n = plant.state_size();
  k1_.setZero(n);
  k2_.setZero(n);
  k3_.setZero(n);
  k4_.setZero(n);
  tmp_.setZero(n);
  t_start_.setZero(plant.robot().n_cables());
}

void PlantStepper::step(Integrator method, double dt, const VecX& tau, const Vec6& w_e, VecX& x) {
  const int m = plant_.robot().n_cables();
  plant_.set_command(tau);  // saturated once; the speed limit applies in each evaluation
  plant_.derivatives(x, w_e, k1_);  // both methods start with the derivatives at x
  t_start_ = plant_.last_tensions().head(m).matrix();
  if (method == Integrator::Rk4) {
    tmp_ = x + (0.5 * dt) * k1_;
    plant_.derivatives(tmp_, w_e, k2_);
    tmp_ = x + (0.5 * dt) * k2_;
    plant_.derivatives(tmp_, w_e, k3_);
    tmp_ = x + dt * k3_;
    plant_.derivatives(tmp_, w_e, k4_);
    x += (dt / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
  } else {
    // Semi-implicit (symplectic) Euler: velocities first, then positions with the new velocities;
    // the orientation is advanced by the exact rotation exp(w dt) (left, w in F_b).
    x.segment<6>(kV) += dt * k1_.segment<6>(kV);
    x.segment(kTheta + m, m) += dt * k1_.segment(kTheta + m, m);
    x.segment<3>(kP) += dt * x.segment<3>(kV);
    x.segment(kTheta, m) += dt * x.segment(kTheta + m, m);
    const Vec3 phi = dt * x.segment<3>(kW).cwiseProduct(plant_.coordinate_mask().tail<3>());
    const double a = phi.norm();
    if (a > 0.0) {
      const Eigen::Quaterniond dq(Eigen::AngleAxisd(a, phi / a));
      const Eigen::Quaterniond q(x(kQ), x(kQ + 1), x(kQ + 2), x(kQ + 3));
      const Eigen::Quaterniond qn = dq * q;
      x(kQ) = qn.w();
      x(kQ + 1) = qn.x();
      x(kQ + 2) = qn.y();
      x(kQ + 3) = qn.z();
    }
  }
  const double n = x.segment<4>(kQ).norm();
  if (n > 0.0) x.segment<4>(kQ) /= n;
}

const char* to_string(Integrator integrator) {
  switch (integrator) {
    case Integrator::Rk4: return "rk4";
    case Integrator::SemiImplicitEuler: return "semi_implicit_euler";
  }
  return "rk4";
}

bool integrator_from_string(const char* name, Integrator& out) {
  return enum_from_name<Integrator, kIntegratorCount>(name, out);
}

}  // namespace cdpr
