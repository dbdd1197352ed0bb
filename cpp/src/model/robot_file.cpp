#include "cdpr/model/robot_file.hpp"

#include "cdpr/model/robot_file_keys.hpp"

#include <yaml-cpp/yaml.h>

#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

namespace cdpr {
namespace {

template <size_t N>
std::set<std::string> key_set(const char* const (&keys)[N]) {
  return {std::begin(keys), std::end(keys)};
}

// The keys of each section (robot_file_keys.hpp); any other key is an error, as in Python.
const std::set<std::string> kTopKeys = key_set(robot_file_keys::kTop);
const std::set<std::string> kDefaultKeys = key_set(robot_file_keys::kDefaults);
const std::set<std::string> kPlatformKeys = key_set(robot_file_keys::kPlatform);
const std::set<std::string> kCableKeys = key_set(robot_file_keys::kCable);
const std::set<std::string> kPulleyKeys = key_set(robot_file_keys::kPulley);
const std::set<std::string> kWinchKeys = [] {
  std::set<std::string> keys;
  for (const WinchField& f : kWinchFields) keys.insert(f.name);
  return keys;
}();

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::invalid_argument(where + ": " + what);
}

// Every key allowed, none given twice (yaml-cpp, like PyYAML, would keep one silently).
void check_keys(const YAML::Node& node, const std::set<std::string>& allowed, const std::string& where) {
  if (!node.IsMap()) fail(where, "expected a mapping");
  std::map<std::string, int> first_line;
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    if (!allowed.count(key)) fail(where, "unknown key '" + key + "'");
    const int line = kv.first.Mark().line + 1;
    const auto [seen, inserted] = first_line.emplace(key, line);
    if (!inserted)  // worded as Python's loader words it
      throw std::invalid_argument("not valid YAML at line " + std::to_string(line) + ": key '" + key +
                                  "' given twice (first at line " + std::to_string(seen->second) + ")");
  }
}

double number(const YAML::Node& node, const std::string& where) {
  if (!node.IsScalar()) fail(where, "expected a number");
  const std::string text = node.Scalar();
  if (text == "true" || text == "false" || text == "True" || text == "False") fail(where, "expected a number, got " + text);
  try {
    return node.as<double>();
  } catch (const YAML::Exception&) {
    fail(where, "expected a number, got '" + text + "'");
  }
}

std::vector<double> numbers(const YAML::Node& node, const std::vector<size_t>& sizes, const std::string& where) {
  bool size_ok = node.IsSequence();
  if (size_ok) {
    size_ok = false;
    for (size_t s : sizes) size_ok = size_ok || node.size() == s;
  }
  if (!size_ok) {
    std::string want;
    for (size_t k = 0; k < sizes.size(); ++k) want += (k ? " or " : "") + std::to_string(sizes[k]);
    fail(where, "expected a list of " + want + " numbers");
  }
  std::vector<double> out;
  for (size_t k = 0; k < node.size(); ++k) out.push_back(number(node[k], where + "[" + std::to_string(k) + "]"));
  return out;
}

bool planar(MotionPattern p) { return p == MotionPattern::Planar1R2T || p == MotionPattern::Point2T; }
bool point_mass(MotionPattern p) { return p == MotionPattern::Point3T || p == MotionPattern::Point2T; }

// A point: 3 coordinates, or [x, z] (y = 0) for the planar patterns.
Vec3 point(const YAML::Node& node, MotionPattern pattern, const std::string& where) {
  const std::vector<double> v = numbers(node, planar(pattern) ? std::vector<size_t>{3, 2} : std::vector<size_t>{3}, where);
  return v.size() == 2 ? Vec3(v[0], 0.0, v[1]) : Vec3(v[0], v[1], v[2]);
}

// E S from a mapping with E and S, or EA; none when it has neither (a NaN written is a value,
// which Robot's checks then name).
std::optional<double> axial_stiffness(const YAML::Node& node, const std::string& where) {
  const bool has_es = node["E"] || node["S"];
  if (has_es && node["EA"]) fail(where, "give either E and S or EA, not both");
  if (node["EA"]) return number(node["EA"], where + ".EA");
  if (has_es) {
    if (!node["E"] || !node["S"]) fail(where, std::string("E and S go together (missing ") + (node["E"] ? "S" : "E") + ")");
    return number(node["E"], where + ".E") * number(node["S"], where + ".S");
  }
  return std::nullopt;
}

// The value of a pulley key for a cable: its own, else the defaults' (recorded as defaulted).
struct PulleyKey {
  YAML::Node node;
  std::string where;
  bool given = false;
};
PulleyKey pulley_key(const YAML::Node& own, const YAML::Node& defaults, const char* key, const std::string& where,
                     std::vector<std::pair<std::string, std::string>>& defaulted) {
  if (own && own[key]) return {own[key], where + ".pulley." + key, true};
  if (defaults && defaults[key]) {
    defaulted.emplace_back(where + ".pulley." + key, std::string("defaults.pulley.") + key);
    return {defaults[key], std::string("defaults.pulley.") + key, true};
  }
  return {YAML::Node(), where + ".pulley." + key, false};
}

// A robot file's description, with the fields its cables took from `defaults` as Robot's checks
// name them ("cables[2].t_max") and as the file wrote them ("defaults.t_max").
struct ParsedFile {
  RobotDescription description;
  std::vector<std::pair<std::string, std::string>> defaulted;
};

ParsedFile parse(const YAML::Node& d) {
  check_keys(d, kTopKeys, "top level");
  for (const char* key : {"name", "motion_pattern", "home_pose", "platform", "cables"})
    if (!d[key]) fail(key, "required key is missing");
  ParsedFile parsed;
  RobotDescription& r = parsed.description;
  if (!d["name"].IsScalar() || d["name"].Scalar().empty()) fail("name", "expected a non-empty string");
  r.name = d["name"].Scalar();
  const std::string pattern = d["motion_pattern"].IsScalar() ? d["motion_pattern"].Scalar() : "";
  if (!motion_pattern_from_string(pattern, r.pattern)) fail("motion_pattern", "expected one of 3R3T, 1R2T, 3T, 2T");
  if (d["gravity"]) {
    const std::vector<double> g = numbers(d["gravity"], {3}, "gravity");
    r.gravity = Vec3(g[0], g[1], g[2]);
  }
  const int n = dof(r.pattern);
  const std::vector<double> home = numbers(d["home_pose"], {static_cast<size_t>(n)},
                                           "home_pose (" + std::string(to_string(r.pattern)) + " coordinates)");
  r.home_pose = Eigen::Map<const VecX>(home.data(), n);

  const YAML::Node defaults = d["defaults"] ? d["defaults"] : YAML::Node(YAML::NodeType::Map);
  check_keys(defaults, kDefaultKeys, "defaults");
  const std::optional<double> default_es = axial_stiffness(defaults, "defaults");

  const YAML::Node platform = d["platform"];
  check_keys(platform, kPlatformKeys, "platform");
  if (!platform["mass"]) fail("platform.mass", "required key is missing");
  r.mass = number(platform["mass"], "platform.mass");
  if (platform["com"]) {
    const std::vector<double> c = numbers(platform["com"], {3}, "platform.com");
    r.com = Vec3(c[0], c[1], c[2]);
  }
  if (platform["inertia"]) {
    const YAML::Node in = platform["inertia"];
    if (in.IsSequence() && in.size() > 0 && in[0].IsSequence()) {
      if (in.size() != 3) fail("platform.inertia", "expected a 3x3 matrix or 3 diagonal values");
      for (int k = 0; k < 3; ++k) {
        const std::vector<double> row = numbers(in[k], {3}, "platform.inertia[" + std::to_string(k) + "]");
        r.inertia.row(k) << row[0], row[1], row[2];
      }
    } else {
      const std::vector<double> diag = numbers(in, {3}, "platform.inertia");
      r.inertia = Vec3(diag[0], diag[1], diag[2]).asDiagonal();
    }
  } else if (!point_mass(r.pattern)) {
    fail("platform.inertia", "required for motion pattern " + std::string(to_string(r.pattern)));
  }

  const YAML::Node default_pulley = defaults["pulley"];
  if (default_pulley) check_keys(default_pulley, kPulleyKeys, "defaults.pulley");

  const YAML::Node cables = d["cables"];
  if (!cables.IsSequence() || cables.size() == 0) fail("cables", "expected a non-empty list of cables");
  const Eigen::Index m = static_cast<Eigen::Index>(cables.size());
  r.exit_points.resize(3, m);
  r.anchor_points.setZero(3, m);
  r.t_min.resize(m);
  r.t_max.resize(m);
  r.ES.resize(m);
  r.l_extra.resize(m);
  r.pulley_radius.setZero(m);
  r.frame_stiffness.setConstant(m, std::numeric_limits<double>::infinity());
  r.pulley_axis.setZero(3, m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const std::string where = "cables[" + std::to_string(i) + "]";
    const YAML::Node c = cables[static_cast<size_t>(i)];
    check_keys(c, kCableKeys, where);
    if (!c["exit_point"]) fail(where + ".exit_point", "required key is missing");
    r.exit_points.col(i) = point(c["exit_point"], r.pattern, where + ".exit_point");
    if (c["anchor_point"]) r.anchor_points.col(i) = point(c["anchor_point"], r.pattern, where + ".anchor_point");
    else if (!point_mass(r.pattern))
      fail(where + ".anchor_point", "required for motion pattern " + std::string(to_string(r.pattern)));
    for (const char* key : {"t_min", "t_max"}) {
      double value;
      if (c[key]) value = number(c[key], where + "." + key);
      else if (defaults[key]) {
        value = number(defaults[key], std::string("defaults.") + key);
        parsed.defaulted.emplace_back(where + "." + key, std::string("defaults.") + key);
      }
      else fail(where + "." + key, std::string("not given, and defaults has no ") + key);
      (std::string(key) == "t_min" ? r.t_min : r.t_max)(i) = value;
    }
    std::optional<double> es = axial_stiffness(c, where);
    if (!es) {
      if (!default_es) fail(where, "no axial stiffness (E and S, or EA), and defaults has none");
      es = default_es;
      parsed.defaulted.emplace_back(where + ": E S", "defaults: E S");
    }
    r.ES(i) = *es;
    r.l_extra(i) = c["l_extra"]       ? number(c["l_extra"], where + ".l_extra")
                   : defaults["l_extra"] ? number(defaults["l_extra"], "defaults.l_extra")
                                         : 0.0;
    if (!c["l_extra"]) parsed.defaulted.emplace_back(where + ".l_extra", "defaults.l_extra");
    if (c["frame_stiffness"]) {
      r.frame_stiffness(i) = number(c["frame_stiffness"], where + ".frame_stiffness");
    } else if (defaults["frame_stiffness"]) {
      r.frame_stiffness(i) = number(defaults["frame_stiffness"], "defaults.frame_stiffness");
      parsed.defaulted.emplace_back(where + ".frame_stiffness", "defaults.frame_stiffness");
    }
    if (c["name"] && !c["name"].IsScalar()) fail(where + ".name", "expected text");
    const YAML::Node pulley = c["pulley"];
    if (pulley) check_keys(pulley, kPulleyKeys, where + ".pulley");
    if (pulley || default_pulley) {
      const PulleyKey radius = pulley_key(pulley, default_pulley, "radius", where, parsed.defaulted);
      if (!radius.given) fail(radius.where, "required key is missing (m; 0 for a point exit)");
      r.pulley_radius(i) = number(radius.node, radius.where);
      const PulleyKey axis = pulley_key(pulley, default_pulley, "axis", where, parsed.defaulted);
      if (axis.given) r.pulley_axis.col(i) = point(axis.node, r.pattern, axis.where);
      else if (r.pulley_radius(i) != 0.0) fail(axis.where, "required key is missing (the swivel axis, a vector)");
    }
  }

  if (d["winch"]) {
    const YAML::Node w = d["winch"];
    check_keys(w, kWinchKeys, "winch");
    for (const WinchField& f : kWinchFields)
      if (w[f.name]) r.winch.*(f.member) = number(w[f.name], std::string("winch.") + f.name);
  }
  return parsed;
}

std::string file_name(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

ParsedFile read_file(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::invalid_argument(path + ": cannot read the robot file");
  } catch (const YAML::ParserException& e) {
    throw std::invalid_argument(file_name(path) + ": not valid YAML at line " + std::to_string(e.mark.line + 1));
  }
  try {
    return parse(root);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(file_name(path) + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(file_name(path) + ": " + e.msg);
  }
}

// Robot's message with a field a cable took from `defaults` named as the file wrote it.
std::string named_as_written(const ParsedFile& parsed, const std::string& message) {
  for (const auto& [taken, written] : parsed.defaulted)
    if (message.compare(0, taken.size(), taken) == 0) return written + message.substr(taken.size());
  return message;
}

}  // namespace

RobotDescription read_robot_file(const std::string& path) { return read_file(path).description; }

Robot load_robot_file(const std::string& path) {
  ParsedFile parsed = read_file(path);
  try {
    return Robot(std::move(parsed.description));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(file_name(path) + ": " + named_as_written(parsed, e.what()));
  }
}

}  // namespace cdpr
