// cdpr_rt_contract: the real-time contract of the core, measured.
//
//   cdpr_rt_contract [--solves N] [--seed S] [--inject none|allocation|exception|message]
//
// Runs N calls of every real-time entry point on random robots (motion patterns 3R3T, 1R2T, 3T,
// 2T; redundancy 1 to 6, so 3 to 12 cables) and random, infeasible, singular, non-finite and
// out-of-range inputs:
//   - TensionDistribution::solve for every TdaMethod, SOTDA in each of its four modes, through
//     both overloads (pose and precomputed geometry);
//   - update_geometry (both overloads) and check_geometry;
//   - ForwardGeometry::solve (both overloads);
//   - the stiffness functions of stiffness.hpp;
//   - Controller::update (several TDA methods, both feedback modes).
// Around each call it counts heap allocations (alloc_counter.hpp: malloc, calloc, realloc and the
// aligned forms, which operator new goes through as well) and C++ exceptions created or thrown
// (exception_counter.hpp: caught-inside throws count too), and checks what every result
// promises: a status that is one of the enum's values, finite numbers whenever the inputs were
// finite, a non-empty message for every non-Ok TdaResult ("" when Ok), tensions within the limits
// to the shared feasibility tolerance when Ok, zero tensions for Singular and InvalidInput.
// Prints one row per entry point and exits 1 on any allocation, exception or breach.
//
// --inject deliberately breaks the contract once per 97 calls of the first row (an allocation, a
// caught throw, or a message that contradicts the status: non-empty when Ok, empty otherwise),
// to show that each counter and check can fail; those calls are tagged [injected].
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "alloc_counter.hpp"
#include "cdpr/kinematics/forward_geometry.hpp"
#include "cdpr/sim/controller.hpp"
#include "cdpr/kinematics/stiffness.hpp"
#include "cdpr/tda/tension_distribution.hpp"
#include "exception_counter.hpp"

using namespace cdpr;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kStatusCount = 5;  // Ok, Infeasible, Singular, NotConverged, InvalidInput

// ---------------------------------------------------------------------------------------------
// Random robots.

enum class RobotKind {
  Normal,      // exit points on a frame around the workspace, anchors facing them
  Tight,       // t_max - t_min a millionth of t_min (+ 1e-6 N): almost every wrench is infeasible
  Concurrent,  // every cable through one point (one platform anchor; one exit point for point masses)
  Pulleys,     // Normal, every cable over a swivelling pulley (radius 5-50 mm, vertical axis)
};
const char* kind_name(RobotKind k) {
  return k == RobotKind::Normal ? "normal" : k == RobotKind::Tight ? "tight" : k == RobotKind::Pulleys ? "pulleys" : "concurrent";
}

struct TestRobot {
  std::unique_ptr<Robot> robot;
  std::unique_ptr<TensionDistribution> tda;
  std::unique_ptr<ForwardGeometry> fk;
  std::vector<std::unique_ptr<Controller>> controllers;
  RobotKind kind = RobotKind::Normal;
  Vec3 size;  // the frame's extent (m)
  std::string label;
};

bool planar(MotionPattern p) { return p == MotionPattern::Planar1R2T || p == MotionPattern::Point2T; }
bool point_mass(MotionPattern p) { return p == MotionPattern::Point3T || p == MotionPattern::Point2T; }

RobotDescription random_description(MotionPattern pattern, int m, RobotKind kind, std::mt19937& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  RobotDescription d;
  d.pattern = pattern;
  d.name = std::string(to_string(pattern)) + "/" + std::to_string(m) + "/" + kind_name(kind);
  const Vec3 size(1.0 + 3.0 * U(rng), planar(pattern) ? 0.0 : 1.0 + 3.0 * U(rng), 1.0 + 3.0 * U(rng));
  const Vec3 centre = size / 2;
  d.exit_points.resize(3, m);
  d.anchor_points = Mat3X::Zero(3, m);
  const double platform = 0.05 + 0.2 * U(rng);  // platform half size (m)
  // The frame's corners first (8, or 4 in the x-z plane), in random order and moved by up to 5 %
  // of the frame, as on most built robots; further cables exit at random points of its faces.
  std::vector<Vec3> corners;
  for (int cx = 0; cx < 2; ++cx)
    for (int cy = 0; cy < (planar(pattern) ? 1 : 2); ++cy)
      for (int cz = 0; cz < 2; ++cz) corners.emplace_back(cx * size.x(), cy * size.y(), cz * size.z());
  std::shuffle(corners.begin(), corners.end(), rng);
  for (int i = 0; i < m; ++i) {
    Vec3 a;
    if (i < static_cast<int>(corners.size())) {
      a = corners[i];
      for (int c = 0; c < 3; ++c) a(c) += 0.05 * size(c) * (2 * U(rng) - 1);
    } else {  // a random point of the box pushed onto a random face
      a = Vec3(size.x() * U(rng), size.y() * U(rng), size.z() * U(rng));
      const int axis = planar(pattern) ? (U(rng) < 0.5 ? 0 : 2) : static_cast<int>(3 * U(rng)) % 3;
      a(axis) = U(rng) < 0.5 ? 0.0 : size(axis);
    }
    d.exit_points.col(i) = a;
    if (!point_mass(pattern)) {  // the platform's corner on the exit point's side, moved a little
      Vec3 b;
      for (int c = 0; c < 3; ++c) b(c) = (a(c) > centre(c) ? platform : -platform) + 0.3 * platform * (2 * U(rng) - 1);
      if (planar(pattern)) b.y() = 0.0;
      d.anchor_points.col(i) = b;
    }
  }
  if (kind == RobotKind::Concurrent) {
    if (point_mass(pattern)) {
      for (int i = 1; i < m; ++i) d.exit_points.col(i) = d.exit_points.col(0);
    } else {
      for (int i = 1; i < m; ++i) d.anchor_points.col(i) = d.anchor_points.col(0);
    }
  }
  d.t_min.resize(m);
  d.t_max.resize(m);
  for (int i = 0; i < m; ++i) {
    d.t_min(i) = 20.0 * U(rng);
    d.t_max(i) = kind == RobotKind::Tight ? d.t_min(i) * (1.0 + 1e-6) + 1e-6 : d.t_min(i) + 50.0 + 450.0 * U(rng);
  }
  d.ES = VecX::Constant(m, 1e4 + 1e5 * U(rng));
  d.l_extra = VecX::Constant(m, U(rng));
  d.mass = 10.0 * U(rng);
  if (!point_mass(pattern)) {
    d.com = Vec3(0.3 * platform * (2 * U(rng) - 1), 0.0, 0.3 * platform * (2 * U(rng) - 1));
    if (!planar(pattern)) d.com.y() = 0.3 * platform * (2 * U(rng) - 1);
    d.inertia = (d.mass * platform * platform / 6.0) * Mat3::Identity();
  }
  if (kind == RobotKind::Pulleys) {  // a zero-length pose then puts an anchor on its swivel axis
    d.pulley_radius.resize(m);
    for (int i = 0; i < m; ++i) d.pulley_radius(i) = 0.005 + 0.045 * U(rng);
    d.pulley_axis = Mat3X::Zero(3, m);
    d.pulley_axis.row(2).setOnes();
  }
  d.home_pose = VecN::Zero(dof(pattern));
  const Pose centre_pose{centre, Mat3::Identity()};
  d.home_pose = coordinates_from_pose(pattern, centre_pose);
  return d;
}

// ---------------------------------------------------------------------------------------------
// Random inputs. Every input is made before the measured call; the categories:

enum class Category { Random, Infeasible, Singular, NonFinite, BadSetting };
constexpr int kCategoryCount = 5;
const char* category_name(Category c) {
  switch (c) {
    case Category::Random: return "random";
    case Category::Infeasible: return "infeasible";
    case Category::Singular: return "singular";
    case Category::NonFinite: return "non-finite";
    case Category::BadSetting: return "bad setting";
  }
  return "?";
}

struct Rng {
  std::mt19937 gen;
  std::uniform_real_distribution<double> U{0.0, 1.0};
  double u() { return U(gen); }
  double sym() { return 2.0 * U(gen) - 1.0; }
  int below(int k) { return std::min(k - 1, static_cast<int>(k * U(gen))); }
  bool chance(double p) { return U(gen) < p; }
  // One of NaN, +inf, -inf.
  double non_finite() {
    const int k = below(3);
    return k == 0 ? kNaN : k == 1 ? kInf : -kInf;
  }
};

Category draw_category(Rng& rng) {
  const double x = rng.u();
  if (x < 0.50) return Category::Random;
  if (x < 0.65) return Category::Infeasible;
  if (x < 0.80) return Category::Singular;
  if (x < 0.95) return Category::NonFinite;
  return Category::BadSetting;
}

VecN random_pose(const TestRobot& tr, Rng& rng) {
  const Robot& r = *tr.robot;
  VecN q = r.home_pose();
  const Pose home = pose_from_coordinates(r.pattern(), q);
  Pose P = home;
  for (int c = 0; c < 3; ++c) P.p(c) += 0.2 * tr.size(c) * rng.sym();
  q = coordinates_from_pose(r.pattern(), P);
  if (r.pattern() == MotionPattern::Spatial3R3T)
    for (int c = 3; c < 6; ++c) q(c) = 0.2 * rng.sym();
  if (r.pattern() == MotionPattern::Planar1R2T) q(2) = 0.2 * rng.sym();
  return q;
}

// A pose where cable i has zero length: p = a_i - R b_i^p, any rotation of the pattern.
VecN zero_length_pose(const TestRobot& tr, Rng& rng) {
  const Robot& r = *tr.robot;
  const int i = rng.below(r.n_cables());
  VecN q = random_pose(tr, rng);
  Pose P = pose_from_coordinates(r.pattern(), q);
  P.p = r.exit_points().col(i) - P.R * r.anchor_points().col(i);
  return coordinates_from_pose(r.pattern(), P);
}

VecN random_wrench(const Robot& r, Rng& rng, double force) {
  VecN w(r.dof());
  const auto& idx = screw_indices(r.pattern());
  for (int c = 0; c < r.dof(); ++c) w(c) = (idx[c] < 3 ? force : 0.1 * force) * rng.sym();
  return w;
}

// The pose and wrench of one TDA call of a category (a Singular call on a concurrent robot is
// any pose; elsewhere a zero-length cable).
void tda_input(const TestRobot& tr, Category cat, Rng& rng, VecN& q, VecN& we) {
  const Robot& r = *tr.robot;
  q = random_pose(tr, rng);
  we = random_wrench(r, rng, 50.0);
  switch (cat) {
    case Category::Random:
    case Category::BadSetting: break;
    case Category::Infeasible:
      // Huge wrenches, or finite numbers at the edge of the range (squares overflow).
      if (rng.chance(0.8)) {
        we = random_wrench(r, rng, std::pow(10.0, 4.0 + 4.0 * rng.u()));
      } else if (rng.chance(0.5)) {
        we = random_wrench(r, rng, 1e300);
      } else {
        q(rng.below(static_cast<int>(q.size()))) = (rng.chance(0.5) ? 1.0 : -1.0) * 1e200;
      }
      break;
    case Category::Singular:
      if (tr.kind != RobotKind::Concurrent || rng.chance(0.3)) q = zero_length_pose(tr, rng);
      break;
    case Category::NonFinite:
      if (rng.chance(0.5)) q(rng.below(static_cast<int>(q.size()))) = rng.non_finite();
      if (rng.chance(0.6)) we(rng.below(static_cast<int>(we.size()))) = rng.non_finite();
      if (all_finite(q) && all_finite(we)) we(0) = kNaN;
      break;
  }
}

// ---------------------------------------------------------------------------------------------
// Rows of the table.

// Marks the calls --inject breaks (their breaches are all listed).
const char* const kInjectedTag = " [injected]";

// What a breach broke (a column each in the breakdown printed after the table).
enum class Kind { Allocation, Exception, Status, Message, NonFinite, Limits, NotZeroed };
constexpr int kKindCount = 7;
const char* kind_label(int k) {
  static const char* labels[kKindCount] = {"allocation", "exception", "status", "message",
                                           "non-finite", "limits", "not zeroed"};
  return labels[k];
}

struct Row {
  std::string name;
  long calls = 0;
  long allocations = 0;
  long exceptions = 0;  // thrown
  long exception_objects = 0;
  long status[kStatusCount] = {0, 0, 0, 0, 0};
  long breaches = 0;
  long by_kind[kKindCount] = {0, 0, 0, 0, 0, 0, 0};
  // Finite inputs beyond 1e100 (a 1e300 N wrench, a pose 1e200 m away) whose outputs overflowed
  // to inf or NaN. The core reports those as InvalidInput ("the numbers overflow"), so a
  // non-finite output is a breach for them too; the count says how many extreme inputs met it.
  long overflows = 0;
  std::vector<std::string> first_overflows;
  double seconds = 0.0;
  double max_us = 0.0;
  std::string slowest;  // the call that took max_us
  std::vector<std::string> first_breaches;  // the first few, for the report

  void breach(Kind kind, const std::string& what) {
    ++breaches;
    ++by_kind[static_cast<int>(kind)];
    // The first few of each kind, for the report, and every one of a call broken on purpose.
    if (by_kind[static_cast<int>(kind)] <= 3 || what.find(kInjectedTag) != std::string::npos)
      first_breaches.push_back(what);
  }
  // A non-finite output for finite inputs: a breach, extreme inputs included (counted apart).
  void non_finite_output(bool extreme, const std::string& what) {
    if (extreme) {
      ++overflows;
      if (first_overflows.size() < 3) first_overflows.push_back(what);
    }
    breach(Kind::NonFinite, what);
  }
  // The status as a count; a value outside the enum is a breach.
  void count_status(Status s, const std::string& where) {
    const int v = static_cast<int>(s);
    if (v < 0 || v >= kStatusCount) {
      breach(Kind::Status, where + ": status " + std::to_string(v) + " is not a Status value");
      return;
    }
    ++status[v];
  }
};

// Wraps one measured call: allocations, exceptions and wall time of `call` alone.
struct Meter {
  using clock = std::chrono::steady_clock;
  cdpr_test::AllocationScope alloc;
  cdpr_test::ExceptionScope exc;
  clock::time_point start = clock::now();
};

template <typename F>
void measure(Row& row, const std::string& where, F&& call) {
  // Nothing of the harness may allocate in here: `where` is built by the caller beforehand.
  Meter meter;
  call();
  const double us = std::chrono::duration<double, std::micro>(Meter::clock::now() - meter.start).count();
  const std::size_t a = meter.alloc.count(), t = meter.exc.thrown(), o = meter.exc.allocated();
  row.seconds += 1e-6 * us;
  if (us > row.max_us) {
    row.max_us = us;
    row.slowest = where;
  }
  ++row.calls;
  if (a) {
    row.allocations += static_cast<long>(a);
    row.breach(Kind::Allocation, where + ": " + std::to_string(a) + " allocation(s)");
  }
  if (t || o) {
    row.exceptions += static_cast<long>(t);
    row.exception_objects += static_cast<long>(o);
    row.breach(Kind::Exception, where + ": " + std::to_string(t) + " exception(s) thrown, " + std::to_string(o) + " created");
  }
}

const char* const kStale = "stale: left from before the call";

enum class Inject { None, Allocation, Exception, Message };
Inject g_inject = Inject::None;

// Deliberate breaches for --inject, at a call of the first row.
void inject_breach(TdaResult& res) {
  switch (g_inject) {
    case Inject::None: break;
    case Inject::Allocation: {
      double* volatile p = new double[4];  // volatile: the compiler may not elide the pair
      delete[] p;
      break;
    }
    case Inject::Exception:
      try {
        throw std::runtime_error("injected");
      } catch (const std::exception&) {
      }
      break;
    case Inject::Message:  // a message that contradicts the status
      res.message = res.status == Status::Ok ? "injected: an Ok result with a message" : kNoMessage;
      break;
  }
}

// SotdaResult::message, if this version of the core has it (checked like TdaResult's).
template <typename T, typename = void>
struct has_message : std::false_type {};
template <typename T>
struct has_message<T, std::void_t<decltype(std::declval<T&>().message)>> : std::true_type {};

template <typename R>
void check_message(Row& row, const std::string& where, Status s, const R& res) {
  if constexpr (has_message<R>::value) {
    const char* msg = res.message;
    if (msg == nullptr) {
      row.breach(Kind::Message, where + ": message is a null pointer");
    } else if (s == Status::Ok && msg[0] != '\0') {
      row.breach(Kind::Message, where + ": Ok with a message: \"" + msg + "\"");
    } else if (s != Status::Ok && msg[0] == '\0') {
      row.breach(Kind::Message, where + ": " + to_string(s) + " with an empty message");
    }
  }
}

bool finite_vec(const VecX& v) { return all_finite(v); }

std::string describe(const TestRobot& tr, Category cat, long k) {
  return tr.robot->name() + " call " + std::to_string(k) + " (" + category_name(cat) + ")";
}

// ---------------------------------------------------------------------------------------------
// TensionDistribution::solve, one row per method (SOTDA: per mode).

void run_tda(Row& row, std::vector<TestRobot>& pool, TdaMethod method, SotdaMode mode, long solves, Rng& rng,
             bool inject) {
  std::vector<std::unique_ptr<TdaResult>> results;
  std::vector<std::unique_ptr<Geometry>> geometries;
  for (auto& tr : pool) {
    results.push_back(std::make_unique<TdaResult>(tr.robot->n_cables()));
    geometries.push_back(std::make_unique<Geometry>(*tr.robot));
  }
  TdaSettings settings;
  settings.sotda.mode = mode;
  VecN q, we;
  for (long k = 0; k < solves; ++k) {
    const int ri = static_cast<int>(k % static_cast<long>(pool.size()));
    TestRobot& tr = pool[ri];
    const Robot& robot = *tr.robot;
    TdaResult& res = *results[ri];
    Geometry& g = *geometries[ri];
    const Category cat = draw_category(rng);
    tda_input(tr, cat, rng, q, we);
    // Settings: SOTDA's vary per call (nu, direction, grid, the small wrench); a bad setting
    // per method where the method has one.
    settings = TdaSettings{};
    settings.sotda.mode = mode;
    settings.sotda.nu = rng.u();
    settings.sotda.direction = Vec3(rng.sym(), rng.sym(), rng.sym());
    settings.sotda.grid = mode == SotdaMode::Grid ? 2 + rng.below(30) : 50;
    settings.sotda.displacements = rng.chance(0.5);
    if (rng.chance(0.3)) settings.sotda.small_wrench = random_wrench(robot, rng, 10.0);
    if (cat == Category::BadSetting) {
      switch (rng.below(8)) {
        case 0: settings.sotda.nu = rng.chance(0.5) ? 1.5 : kNaN; break;
        case 1: settings.sotda.direction = rng.chance(0.5) ? Vec3::Zero() : Vec3(kNaN, 0, 1); break;
        case 2: {
          // Outside [2, sqrt(capacity)], which sotda.hpp makes InvalidInput. Optimal mode gets
          // just one past the top only: it runs grid^2 samples, so an accepted 100000 takes hours.
          const int capacity = tr.tda->sotda_solver().capacity();
          int top = 1;
          while ((top + 1) * (top + 1) <= capacity) ++top;
          settings.sotda.grid = rng.chance(0.5) ? 1 : mode == SotdaMode::Optimal ? top + 1 : 100000;
          break;
        }
        case 3: settings.qp.max_iterations = 0; settings.lp.max_iterations = 0; break;
        case 4: settings.qp.tolerance = kNaN; settings.lp.tolerance = -1.0; break;
        case 5: settings.dykstra.max_iterations = 0; settings.gradient.p = 1.0; break;
        case 6: settings.dykstra.t_ref = VecX::Constant(robot.n_cables(), kNaN); settings.gradient.tolerance = kNaN; break;
        case 7: settings.sotda.small_wrench = VecN::Constant(robot.dof(), kNaN); settings.gradient.max_iterations = -3; break;
      }
    } else if (method == TdaMethod::Dykstra && rng.chance(0.3)) {
      settings.dykstra.t_ref = VecX::Constant(robot.n_cables(), 100.0 * rng.u());  // sized before the call
    }
    // Half the calls through the geometry overload (its geometry computed here, outside the
    // measurement; a non-finite pose then becomes a non-finite W entry).
    const bool by_geometry = rng.chance(0.5);
    if (by_geometry) {
      const Status gs = update_geometry(robot, q, g);
      if (gs == Status::InvalidInput) {
        update_geometry(robot, robot.home_pose(), g);
        g.W(rng.below(static_cast<int>(g.W.size()))) = rng.non_finite();
      }
    }
    const bool inputs_finite = all_finite(q) && all_finite(we);
    const bool extreme = inputs_finite && std::max(q.cwiseAbs().maxCoeff(), we.cwiseAbs().maxCoeff()) > 1e100;
    const bool inject_now = inject && g_inject != Inject::None && k % 97 == 13;
    const std::string where =
        describe(tr, cat, k) + (by_geometry ? " [geometry]" : " [pose]") + (inject_now ? kInjectedTag : "");
    Status st = Status::InvalidInput;
    // A sentinel in the result: a message still pointing at it after the call was not set by
    // this call (a stale message from an earlier solve, which may say something else).
    res.message = kStale;
    measure(row, where, [&] {
      st = by_geometry ? tr.tda->solve(method, g, we, settings, res) : tr.tda->solve(method, q, we, settings, res);
      if (inject_now) inject_breach(res);
    });
    row.count_status(st, where);
    if (st != res.status) row.breach(Kind::Status, where + ": returned " + to_string(st) + ", result says " + to_string(res.status));
    check_message(row, where, st, res);
    if (res.message == kStale) row.breach(Kind::Message, where + ": " + to_string(st) + ", message not set by the call");
    if (res.tensions.size() != robot.n_cables()) {
      row.breach(Kind::Status, where + ": tension vector resized");
      continue;
    }
    if (inputs_finite && !(finite_vec(res.tensions) && std::isfinite(res.residual) && std::isfinite(res.bound_violation)))
      row.non_finite_output(extreme, where + ": " + to_string(st) + " with non-finite tensions/residual for finite inputs");
    if (st == Status::Ok) {
      double scale = 1.0;
      for (int i = 0; i < robot.n_cables(); ++i)
        scale = std::max({scale, std::fabs(robot.t_min()(i)), std::fabs(robot.t_max()(i))});
      const double tol = kFeasibilityTolerance * scale;
      for (int i = 0; i < robot.n_cables(); ++i)
        if (!(res.tensions(i) >= robot.t_min()(i) - tol && res.tensions(i) <= robot.t_max()(i) + tol)) {
          char buf[200];
          std::snprintf(buf, sizeof buf, ": Ok but cable %d at %.17g outside [%.17g, %.17g]", i + 1, res.tensions(i),
                        robot.t_min()(i), robot.t_max()(i));
          row.breach(Kind::Limits, where + buf);
          break;
        }
    }
    if ((st == Status::Singular || st == Status::InvalidInput) && res.tensions.cwiseAbs().maxCoeff() != 0.0)
      row.breach(Kind::NotZeroed, where + ": " + to_string(st) + " with non-zero tensions");
    if (method == TdaMethod::Sotda) {
      // SotdaSolver::solve: "grid < 2 or grid^2 > capacity" is InvalidInput (checked for the two
      // modes that use the grid, when the solve went on to a result: a Singular geometry may be
      // found first).
      const int grid = settings.sotda.grid, capacity = tr.tda->sotda_solver().capacity();
      if ((mode == SotdaMode::Grid || mode == SotdaMode::Optimal) && (grid < 2 || grid > capacity / grid) &&
          (st == Status::Ok || st == Status::Infeasible || st == Status::NotConverged))
        row.breach(Kind::Status, where + ": grid " + std::to_string(grid) + " (capacity " + std::to_string(capacity) +
                                     ") accepted, " + to_string(st));
      const SotdaResult& so = tr.tda->sotda();
      // The pose overload's InvalidInput (bad pose or wrench) is decided before SOTDA runs.
      const bool sotda_ran = so.status == st;
      if (sotda_ran) check_message(row, where + " (SotdaResult)", st, so);
      if (inputs_finite && sotda_ran && !(finite_vec(so.tensions_is) && finite_vec(so.tensions_so) &&
                                          finite_vec(so.tensions_bary) && std::isfinite(so.residual)))
        row.non_finite_output(extreme, where + ": SotdaResult with non-finite tensions for finite inputs");
    }
  }
}

// ---------------------------------------------------------------------------------------------
// update_geometry and check_geometry.

bool geometry_finite(const Geometry& g) {
  return all_finite(g.b) && all_finite(g.L) && all_finite(g.l) && all_finite(g.u) && all_finite(g.k) &&
         all_finite(g.W6) && all_finite(g.W) && all_finite(g.wg6) && all_finite(g.wg);
}

void run_update_geometry(Row& row, std::vector<TestRobot>& pool, long calls, Rng& rng) {
  std::vector<std::unique_ptr<Geometry>> geometries;
  for (auto& tr : pool) geometries.push_back(std::make_unique<Geometry>(*tr.robot));
  VecN q, we;
  for (long k = 0; k < calls; ++k) {
    const int ri = static_cast<int>(k % static_cast<long>(pool.size()));
    TestRobot& tr = pool[ri];
    const Robot& robot = *tr.robot;
    Geometry& g = *geometries[ri];
    const Category cat = draw_category(rng);
    tda_input(tr, cat, rng, q, we);
    if (cat == Category::BadSetting) q.resize(robot.dof() == 6 ? 3 : 6);  // a wrong size
    const bool by_pose = rng.chance(0.5);
    Pose P;
    if (by_pose) {
      P = all_finite(q) && q.size() == robot.dof() ? pose_from_coordinates(robot.pattern(), q) : Pose{};
      if (!all_finite(q)) P.R(rng.below(9)) = rng.non_finite();
      if (cat == Category::Infeasible && rng.chance(0.5)) P.R *= 1e150;  // finite, not a rotation
    }
    const bool finite = by_pose ? all_finite(P.p) && all_finite(P.R) : all_finite(q);
    const bool huge = by_pose ? (P.p.cwiseAbs().maxCoeff() > 1e100 || P.R.cwiseAbs().maxCoeff() > 1e100)
                              : (q.size() > 0 && q.cwiseAbs().maxCoeff() > 1e100);
    const std::string where = describe(tr, cat, k) + (by_pose ? " [Pose]" : " [coordinates]");
    Status st = Status::InvalidInput, chk = Status::InvalidInput;
    measure(row, where, [&] {
      st = by_pose ? update_geometry(robot, P, g) : update_geometry(robot, q, g);
      chk = check_geometry(robot, g);
    });
    row.count_status(st, where);
    row.count_status(chk, where + " check_geometry");
    if (!finite && st != Status::InvalidInput) row.breach(Kind::Status, where + ": non-finite pose gave " + to_string(st));
    if (st == Status::Ok && !geometry_finite(g)) row.non_finite_output(huge, where + ": Ok with a non-finite geometry");
    if (st == Status::Ok && chk != Status::Ok)
      row.non_finite_output(huge, where + ": update_geometry Ok, check_geometry " + to_string(chk));
  }
}

// ---------------------------------------------------------------------------------------------
// ForwardGeometry::solve.

void run_forward_geometry(Row& row, std::vector<TestRobot>& pool, long calls, Rng& rng) {
  std::vector<std::unique_ptr<ForwardGeometryResult>> results;
  std::vector<std::unique_ptr<Geometry>> geometries;
  std::vector<VecX> lengths;
  for (auto& tr : pool) {
    results.push_back(std::make_unique<ForwardGeometryResult>());
    geometries.push_back(std::make_unique<Geometry>(*tr.robot));
    lengths.emplace_back(tr.robot->n_cables());
  }
  ForwardGeometrySettings settings;
  VecN q, we, guess;
  for (long k = 0; k < calls; ++k) {
    const int ri = static_cast<int>(k % static_cast<long>(pool.size()));
    TestRobot& tr = pool[ri];
    const Robot& robot = *tr.robot;
    ForwardGeometryResult& res = *results[ri];
    Geometry& g = *geometries[ri];
    VecX& l = lengths[ri];
    const Category cat = draw_category(rng);
    q = random_pose(tr, rng);
    update_geometry(robot, q, g);
    l = g.l;
    guess = q;
    for (int c = 0; c < guess.size(); ++c) guess(c) += 0.05 * rng.sym();
    settings = ForwardGeometrySettings{};
    switch (cat) {
      case Category::Random:
        // Exact lengths mostly; else stretch-like noise, which no pose reproduces (NotConverged).
        if (rng.chance(0.3))
          for (int i = 0; i < l.size(); ++i) l(i) *= 1.0 + 1e-4 * rng.sym();
        break;
      case Category::Infeasible:  // lengths no pose has
        if (rng.chance(0.5)) {
          for (int i = 0; i < l.size(); ++i) l(i) = 10.0 * tr.size.maxCoeff() * rng.u();
        } else {
          l *= rng.chance(0.5) ? 1e-3 : 1e3;
        }
        break;
      case Category::Singular:  // a zero length, or a guess where a cable has zero length
        if (rng.chance(0.5)) l(rng.below(static_cast<int>(l.size()))) = 0.0;
        else guess = zero_length_pose(tr, rng);
        break;
      case Category::NonFinite:
        if (rng.chance(0.5)) l(rng.below(static_cast<int>(l.size()))) = rng.non_finite();
        else guess(rng.below(static_cast<int>(guess.size()))) = rng.non_finite();
        break;
      case Category::BadSetting:
        switch (rng.below(3)) {
          case 0: settings.max_iterations = 0; break;
          case 1: settings.tolerance = rng.chance(0.5) ? kNaN : -1.0; break;
          case 2: l(rng.below(static_cast<int>(l.size()))) = -1.0; break;  // a negative length
        }
        break;
    }
    const bool by_pose = rng.chance(0.5);
    Pose P = all_finite(guess) ? pose_from_coordinates(robot.pattern(), guess) : Pose{};
    if (by_pose && !all_finite(guess)) P.p(rng.below(3)) = rng.non_finite();
    const bool finite = all_finite(l) && all_finite(guess);
    const std::string where = describe(tr, cat, k) + (by_pose ? " [Pose guess]" : " [coordinates guess]");
    Status st = Status::InvalidInput;
    measure(row, where, [&] {
      st = by_pose ? tr.fk->solve(l, P, settings, res) : tr.fk->solve(l, guess, settings, res);
    });
    row.count_status(st, where);
    if (st != res.status) row.breach(Kind::Status, where + ": returned " + to_string(st) + ", result says " + to_string(res.status));
    if (!finite && st != Status::InvalidInput) row.breach(Kind::Status, where + ": non-finite input gave " + to_string(st));
    if (finite && st != Status::InvalidInput && !(all_finite(res.pose) && std::isfinite(res.residual)))
      row.breach(Kind::NonFinite, where + ": " + to_string(st) + " with a non-finite pose or residual for finite inputs");
    if (st == Status::Ok && !(res.residual <= tr.fk->residual_tolerance))
      row.breach(Kind::Limits, where + ": Ok with residual " + std::to_string(res.residual));
  }
}

// ---------------------------------------------------------------------------------------------
// The stiffness functions, all of them per call, on a geometry of any status.

void run_stiffness(Row& row, std::vector<TestRobot>& pool, long calls, Rng& rng) {
  std::vector<std::unique_ptr<Geometry>> geometries;
  std::vector<VecX> tensions;
  for (auto& tr : pool) {
    geometries.push_back(std::make_unique<Geometry>(*tr.robot));
    tensions.emplace_back(tr.robot->n_cables());
  }
  Mat6 K_p, A_i, K_a, K_c, H, K_g, K6;
  MatN K, Kr;
  VecN q, we;
  for (long k = 0; k < calls; ++k) {
    const int ri = static_cast<int>(k % static_cast<long>(pool.size()));
    TestRobot& tr = pool[ri];
    const Robot& robot = *tr.robot;
    Geometry& g = *geometries[ri];
    VecX& t = tensions[ri];
    const Category cat = draw_category(rng);
    tda_input(tr, cat == Category::NonFinite ? Category::Random : cat, rng, q, we);
    const Status gs = update_geometry(robot, q, g);
    for (int i = 0; i < t.size(); ++i) t(i) = robot.t_min()(i) + (robot.t_max()(i) - robot.t_min()(i)) * rng.u();
    if (cat == Category::Infeasible) t *= 1e6;
    if (cat == Category::NonFinite) t(rng.below(static_cast<int>(t.size()))) = rng.non_finite();
    const bool finite = gs == Status::Ok && all_finite(t);
    const bool extreme = q.cwiseAbs().maxCoeff() > 1e100;
    const int cable = rng.below(robot.n_cables());
    const std::string where = describe(tr, cat, k) + " [geometry " + to_string(gs) + "]";
    measure(row, where, [&] {
      passive_stiffness(g, K_p);
      active_stiffness_of_cable(g, cable, A_i);
      active_stiffness(g, t, K_a);
      cable_stiffness(g, t, K_c);
      length_hessian(g, t, H);
      gravity_stiffness(robot, g, K_g);
      stiffness(robot, g, t, K);
      reduce_to_pattern(robot.pattern(), K_c, Kr);
    });
    row.count_status(gs, where);
    if (finite && !(all_finite(K_p) && all_finite(A_i) && all_finite(K_a) && all_finite(K_c) && all_finite(H) &&
                    all_finite(K_g) && all_finite(K) && all_finite(Kr)))
      row.non_finite_output(extreme, where + ": non-finite stiffness for a finite geometry and tensions");
    if (K.rows() != robot.dof() || K.cols() != robot.dof()) row.breach(Kind::Status, where + ": K is not n x n");
  }
}

// ---------------------------------------------------------------------------------------------
// Controller::update.

void run_controller(Row& row, std::vector<TestRobot>& pool, long calls, Rng& rng) {
  std::vector<std::unique_ptr<ControllerInput>> inputs;
  std::vector<std::unique_ptr<ControllerOutput>> outputs;
  std::vector<std::unique_ptr<Geometry>> geometries;
  for (auto& tr : pool) {
    inputs.push_back(std::make_unique<ControllerInput>(*tr.robot));
    outputs.push_back(std::make_unique<ControllerOutput>(*tr.robot));
    geometries.push_back(std::make_unique<Geometry>(*tr.robot));
  }
  VecN q, we;
  for (long k = 0; k < calls; ++k) {
    const int ri = static_cast<int>(k % static_cast<long>(pool.size()));
    TestRobot& tr = pool[ri];
    const Robot& robot = *tr.robot;
    const int n = robot.dof(), m = robot.n_cables();
    Controller& c = *tr.controllers[static_cast<std::size_t>(rng.below(static_cast<int>(tr.controllers.size())))];
    ControllerInput& in = *inputs[ri];
    ControllerOutput& out = *outputs[ri];
    Geometry& g = *geometries[ri];
    const Category cat = draw_category(rng);
    q = random_pose(tr, rng);
    if (rng.chance(0.05)) c.reset(q, VecX::Constant(m, robot.t_min().maxCoeff() + 1.0));  // set-up, unmeasured
    if (cat == Category::Singular) q = zero_length_pose(tr, rng);
    update_geometry(robot, q, g);
    in.l0 = g.l;
    for (int i = 0; i < m; ++i) in.l0(i) *= 1.0 - 1e-4 * rng.u();  // stretch: l0 a little short
    for (int i = 0; i < m; ++i) in.theta_dot(i) = 2.0 * rng.sym();
    in.pose = q;
    for (int j = 0; j < n; ++j) {
      in.twist(j) = 0.2 * rng.sym();
      in.pose_d(j) = q(j) + 0.01 * rng.sym();
      in.twist_d(j) = 0.2 * rng.sym();
      in.twist_rate_d(j) = 2.0 * rng.sym();
    }
    if (cat == Category::Infeasible) {
      for (int j = 0; j < n; ++j) in.twist_rate_d(j) = 1e5 * rng.sym();
      if (rng.chance(0.3)) in.l0 *= 3.0;  // lengths no pose has
    }
    if (cat == Category::NonFinite || cat == Category::BadSetting) {
      VecX* vx[] = {&in.l0, &in.theta_dot};
      VecN* vn[] = {&in.pose, &in.twist, &in.pose_d, &in.twist_d, &in.twist_rate_d};
      const int pick = rng.below(7);
      if (pick < 2) (*vx[pick])(rng.below(m)) = rng.non_finite();
      else (*vn[pick - 2])(rng.below(n)) = rng.non_finite();
    }
    const bool finite = all_finite(in.l0) && all_finite(in.theta_dot) && all_finite(in.pose) && all_finite(in.twist) &&
                        all_finite(in.pose_d) && all_finite(in.twist_d) && all_finite(in.twist_rate_d);
    const std::string where = describe(tr, cat, k);
    Status st = Status::InvalidInput;
    measure(row, where, [&] { st = c.update(in, out); });
    row.count_status(st, where);
    if (st != out.tda_status && st != Status::InvalidInput)
      row.breach(Kind::Status, where + ": returned " + to_string(st) + ", output says " + to_string(out.tda_status));
    if (finite && !(all_finite(out.tau) && all_finite(out.tensions) && all_finite(out.pose_measured) &&
                    all_finite(out.twist_measured)))
      row.breach(Kind::NonFinite, where + ": " + to_string(st) + " with non-finite torques/tensions/pose for finite inputs");
  }
}

// ---------------------------------------------------------------------------------------------

std::vector<TestRobot> make_pool(std::mt19937& gen) {
  std::vector<TestRobot> pool;
  const MotionPattern patterns[] = {MotionPattern::Spatial3R3T, MotionPattern::Planar1R2T, MotionPattern::Point3T,
                                    MotionPattern::Point2T};
  const int redundancies[] = {1, 2, 3, 4, 6};
  const RobotKind kinds[] = {RobotKind::Normal, RobotKind::Pulleys, RobotKind::Tight, RobotKind::Concurrent};
  int made = 0;
  for (MotionPattern pattern : patterns)
    for (int r : redundancies)
      for (RobotKind kind : kinds) {
        TestRobot tr;
        tr.kind = kind;
        const int m = dof(pattern) + r;
        RobotDescription d;
        for (int attempt = 0;; ++attempt) {  // a random home pose may put a cable at zero length
          d = random_description(pattern, m, kind, gen);
          try {
            tr.robot = std::make_unique<Robot>(d);  // set-up: throws are allowed (and counted outside rows)
            break;
          } catch (const std::invalid_argument& e) {
            if (attempt > 20) {
              std::fprintf(stderr, "could not make a robot %s: %s\n", d.name.c_str(), e.what());
              std::exit(2);
            }
          }
        }
        tr.size = Vec3(d.exit_points.row(0).maxCoeff(), d.exit_points.row(1).maxCoeff(), d.exit_points.row(2).maxCoeff());
        tr.tda = std::make_unique<TensionDistribution>(*tr.robot);
        tr.fk = std::make_unique<ForwardGeometry>(*tr.robot);
        // Two controllers per robot, the TDA methods taken in turn over the pool, so every
        // method runs in the loop with both feedbacks.
        for (int j = 0; j < 2; ++j) {
          ControllerSettings cs;
          cs.kp = VecN::Constant(dof(pattern), 1000.0);
          cs.kd = VecN::Constant(dof(pattern), 50.0);
          cs.feedback = j == 0 ? Feedback::Encoders : Feedback::TruePose;
          cs.friction_compensation = (made % 3) == 0;
          const auto method = static_cast<TdaMethod>((made / 2 + j) % kTdaMethodCount);
          TdaSettings ts;
          ts.sotda.nu = 0.5;
          tr.controllers.push_back(
              std::make_unique<Controller>(*tr.robot, cs, method, ts, 1e-3));
          tr.controllers.back()->reset(tr.robot->home_pose(), VecX::Constant(m, d.t_min.maxCoeff() + 1.0));
        }
        ++made;
        pool.push_back(std::move(tr));
      }
  return pool;
}

void print_row(const Row& r) {
  const double us = r.calls ? 1e6 * r.seconds / static_cast<double>(r.calls) : 0.0;
  std::printf("%-24s %8ld %6ld %5ld %8ld %8ld %8ld %8ld %8ld %8ld %8ld %9.2f %9.1f\n", r.name.c_str(), r.calls,
              r.allocations, std::max(r.exceptions, r.exception_objects), r.status[0], r.status[1], r.status[2],
              r.status[3], r.status[4], r.breaches, r.overflows, us, r.max_us);
}

}  // namespace

int main(int argc, char** argv) {
  long solves = 2000;
  unsigned seed = 12345;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--solves" && i + 1 < argc) {
      solves = std::atol(argv[++i]);
    } else if (a == "--seed" && i + 1 < argc) {
      seed = static_cast<unsigned>(std::atol(argv[++i]));
    } else if (a == "--inject" && i + 1 < argc) {
      const std::string w = argv[++i];
      g_inject = w == "allocation" ? Inject::Allocation : w == "exception" ? Inject::Exception
                 : w == "message"  ? Inject::Message
                                   : Inject::None;
      if (g_inject == Inject::None && w != "none") {
        std::fprintf(stderr, "--inject: allocation, exception, message or none\n");
        return 2;
      }
    } else {
      std::fprintf(stderr, "usage: cdpr_rt_contract [--solves N] [--seed S] [--inject none|allocation|exception|message]\n");
      return 2;
    }
  }
  if (solves < 1) {
    std::fprintf(stderr, "--solves must be >= 1\n");
    return 2;
  }
  std::mt19937 gen(seed);
  std::vector<TestRobot> pool = make_pool(gen);
  Rng rng{std::mt19937(seed + 1)};

  std::vector<Row> rows;
  auto new_row = [&](const std::string& name) -> Row& {
    rows.emplace_back();
    rows.back().name = name;
    return rows.back();
  };
  rows.reserve(32);
  const SotdaMode modes[] = {SotdaMode::Vertices, SotdaMode::AllVertices, SotdaMode::Grid, SotdaMode::Optimal};
  bool first = true;
  for (SotdaMode mode : modes) {
    run_tda(new_row(std::string("sotda/") + to_string(mode)), pool, TdaMethod::Sotda, mode, solves, rng, first);
    first = false;
  }
  for (int mi = 1; mi < kTdaMethodCount; ++mi) {
    const auto method = static_cast<TdaMethod>(mi);
    run_tda(new_row(to_string(method)), pool, method, SotdaMode::Vertices, solves, rng, false);
  }
  run_update_geometry(new_row("update_geometry+check"), pool, solves, rng);
  run_forward_geometry(new_row("ForwardGeometry::solve"), pool, solves, rng);
  run_stiffness(new_row("stiffness (8 functions)"), pool, solves, rng);
  run_controller(new_row("Controller::update"), pool, solves, rng);

  std::printf("%zu robots (3R3T, 1R2T, 3T, 2T; redundancy 1, 2, 3, 4, 6; normal, tight limits, concurrent cables); "
              "inputs: 50%% random, 15%% infeasible, 15%% singular, 15%% non-finite, 5%% bad settings\n",
              pool.size());
  std::printf("%-24s %8s %6s %5s %8s %8s %8s %8s %8s %8s %8s %9s %9s\n", "entry point", "calls", "allocs", "exc",
              "ok", "infeas", "singular", "not_conv", "invalid", "breaches", "overflow", "us/call", "max us");
  long allocations = 0, exceptions = 0, breaches = 0;
  for (const Row& r : rows) {
    print_row(r);
    allocations += r.allocations;
    exceptions += r.exceptions + r.exception_objects;
    breaches += r.breaches;
  }
  std::printf("\nslowest call of each entry point:\n");
  for (const Row& r : rows) std::printf("  %-24s %9.1f us  %s\n", r.name.c_str(), r.max_us, r.slowest.c_str());
  if (breaches) {
    std::printf("\nbreaches by kind:\n%-24s", "entry point");
    for (int k = 0; k < kKindCount; ++k) std::printf(" %10s", kind_label(k));
    std::printf("\n");
    for (const Row& r : rows) {
      if (!r.breaches) continue;
      std::printf("%-24s", r.name.c_str());
      for (int k = 0; k < kKindCount; ++k) std::printf(" %10ld", r.by_kind[k]);
      std::printf("\n");
    }
  }
  for (const Row& r : rows)
    for (const auto& b : r.first_breaches) std::printf("BREACH %s: %s\n", r.name.c_str(), b.c_str());
  for (const Row& r : rows)
    for (const auto& b : r.first_overflows) std::printf("overflow (a breach) %s: %s\n", r.name.c_str(), b.c_str());
  std::printf("%s: %ld allocations, %ld exceptions, %ld breaches in %zu entry points x %ld calls\n",
              breaches ? "CONTRACT BROKEN" : "contract held", allocations, exceptions, breaches, rows.size(), solves);
  return breaches ? 1 : 0;
}
