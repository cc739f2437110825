// Scenario YAML loading (keys documented in scenarios/README.md).
#include "fopid/scenario_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <functional>
#include <iomanip>
#include <limits>
#include <new>
#include <optional>
#include <set>
#include <sstream>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "rdyn/io.hpp"
#include "rdyn/urdf_chain.hpp"

namespace fopid {

namespace {

// Where we are in the file, for messages "file:line:column: key: reason".
struct Reader {
  std::string source;

  [[noreturn]] void fail(const YAML::Node& node, const std::string& key,
                         const std::string& reason) const {
    std::ostringstream s;
    s << source;
    const YAML::Mark mark = node.Mark();
    if (!mark.is_null()) s << ":" << mark.line + 1 << ":" << mark.column + 1;
    s << ": " << key << ": " << reason;
    throw ScenarioError(s.str());
  }

  // Refuses keys not in `allowed` and duplicate keys; `node` must be a map.
  void check_map(const YAML::Node& node, const std::string& key,
                 const std::set<std::string>& allowed) const {
    if (!node.IsMap()) fail(node, key, "expected a map");
    std::set<std::string> seen;
    for (const auto& item : node) {
      // A key that is a list or a map (`{[a]: 1}`, `? [x]`) has no string value: as<std::string>
      // would throw YAML::TypedBadConversion past the caller (found by fuzz/scenario_yaml).
      if (!item.first.IsScalar()) fail(item.first, key, "a key must be a plain string");
      const std::string name = item.first.as<std::string>();
      const std::string full = key.empty() ? name : key + "." + name;
      if (!allowed.count(name)) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(item.first, full, "unknown key (allowed: " + list + ")");
      }
      if (!seen.insert(name).second) fail(item.first, full, "duplicate key");
    }
  }

  double number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, key, "expected a number");
    double value = 0.0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, key, "not a number: '" + node.Scalar() + "'");
    }
    if (!std::isfinite(value)) fail(node, key, "must be finite, got " + node.Scalar());
    return value;
  }

  double positive(const YAML::Node& node, const std::string& key) const {
    const double v = number(node, key);
    if (!(v > 0.0)) fail(node, key, "must be > 0, got " + node.Scalar());
    return v;
  }

  double non_negative(const YAML::Node& node, const std::string& key) const {
    const double v = number(node, key);
    if (v < 0.0) fail(node, key, "must be >= 0, got " + node.Scalar());
    return v;
  }

  bool boolean(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, key, "expected true or false");
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
      fail(node, key, "expected true or false, got '" + node.Scalar() + "'");
    }
  }

  std::string text(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, key, "expected a string");
    return node.Scalar();
  }

  long integer(const YAML::Node& node, const std::string& key, long min) const {
    const double v = number(node, key);
    if (v != std::floor(v) || v < static_cast<double>(min) || v > 9.0e15) {
      // 9e15: every integer up to it is exact in the double the value is read as.
      fail(node, key,
           "expected an integer in [" + std::to_string(min) + ", 9e15], got " + node.Scalar());
    }
    return static_cast<long>(v);
  }

  // A scalar (same value for every joint) or a list of `n` numbers.
  JointVector joints(const YAML::Node& node, const std::string& key, int n) const {
    if (node.IsScalar()) return JointVector::Constant(n, number(node, key));
    if (!node.IsSequence())
      fail(node, key, "expected a number or a list of " + std::to_string(n) + " numbers");
    if (static_cast<int>(node.size()) != n) {
      fail(node, key,
           "expected " + std::to_string(n) + " values (one per joint), got " +
               std::to_string(node.size()));
    }
    JointVector v(n);
    for (int i = 0; i < n; ++i) v(i) = number(node[i], key + "[" + std::to_string(i) + "]");
    return v;
  }

  JointVector joints_list(const YAML::Node& node, const std::string& key, int n) const {
    if (!node.IsSequence())
      fail(node, key, "expected a list of " + std::to_string(n) + " numbers (one per joint)");
    return joints(node, key, n);
  }
};

// Whether `path` is a regular file. Errors other than "not found" (a name longer than NAME_MAX,
// a folder that cannot be searched) become a ScenarioError at `node`: the throwing
// std::filesystem::is_regular_file let filesystem_error out of parse_scenario for a `model:` of
// 300 characters (ENAMETOOLONG; tests/fuzz_regression).
bool is_file(const Reader& r, const YAML::Node& node, const std::filesystem::path& path) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found) return false;
  if (ec) r.fail(node, "model", "cannot be checked: " + ec.message());
  return std::filesystem::is_regular_file(status);
}

// model_options: the chain selection of urdf2dyn (--root, --tip, --lock, ...).
rdyn::ChainOptions read_model_options(const Reader& r, const YAML::Node& node) {
  r.check_map(node, "model_options", {"root", "tip", "lock", "allow_nonphysical_inertia"});
  rdyn::ChainOptions o;
  if (node["root"]) o.root = r.text(node["root"], "model_options.root");
  if (node["tip"]) o.tip = r.text(node["tip"], "model_options.tip");
  if (const YAML::Node lock = node["lock"]) {
    if (!lock.IsMap()) r.fail(lock, "model_options.lock", "expected a map {joint: value}");
    for (const auto& item : lock) {
      if (!item.first.IsScalar())
        r.fail(item.first, "model_options.lock", "a joint name must be a plain string");
      const std::string name = item.first.Scalar();
      const std::string key = "model_options.lock." + name;
      if (!o.locks.emplace(name, r.number(item.second, key)).second) {
        r.fail(item.first, key, "duplicate key");
      }
    }
  }
  if (node["allow_nonphysical_inertia"]) {
    o.allow_nonphysical_inertia =
        r.boolean(node["allow_nonphysical_inertia"], "model_options.allow_nonphysical_inertia");
  }
  return o;
}

std::filesystem::path resolve_model(const Reader& r, const YAML::Node& node,
                                    const std::filesystem::path& base_dir,
                                    const LoadOptions& options) {
  const std::filesystem::path name = r.text(node, "model");
  if (name.is_absolute()) {
    if (!is_file(r, node, name)) {
      std::error_code ec;
      r.fail(node, "model",
             "'" + name.string() + "' " +
                 (std::filesystem::is_directory(name, ec) ? "is a directory, not a URDF file"
                  : std::filesystem::exists(name, ec)     ? "is not a regular file"
                                                          : "does not exist"));
    }
    return name;
  }
  std::vector<std::filesystem::path> candidates = {base_dir / name};
  if (!options.models_dir.empty()) {
    candidates.push_back(options.models_dir / name);
  } else {
    candidates.push_back(base_dir / ".." / "models" / name);
    const std::filesystem::path shipped = data_dir();
    if (!shipped.empty()) candidates.push_back(shipped / "models" / name);
  }
  for (const auto& c : candidates) {
    if (is_file(r, node, c)) return c.lexically_normal();
  }
  r.fail(node, "model",
         "'" + name.string() + "' not found next to the scenario nor in the models folder");
}

// A quintic segment's duration, s: > 0 and at least kMinSegment (trajectory.hpp).
double segment_duration(const Reader& r, const YAML::Node& node, const std::string& key) {
  const double duration = r.positive(node, key);
  if (!(duration >= kMinSegment)) r.fail(node, key, "must be at least 1e-9 s");
  return duration;
}

Reference read_trajectory(const Reader& r, const YAML::Node& node, int n) {
  r.check_map(node, "trajectory", {"q_init", "q_fin", "duration", "start", "waypoints"});
  if (node["waypoints"]) {
    if (node["q_init"] || node["q_fin"] || node["duration"]) {
      r.fail(node, "trajectory", "give either q_init/q_fin/duration or start/waypoints");
    }
    if (!node["start"]) r.fail(node, "trajectory.start", "missing");
    const JointVector start = r.joints_list(node["start"], "trajectory.start", n);
    const YAML::Node list = node["waypoints"];
    if (!list.IsSequence() || list.size() == 0) {
      r.fail(list, "trajectory.waypoints", "expected a non-empty list of {q, duration}");
    }
    std::vector<Waypoint> points;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string key = "trajectory.waypoints[" + std::to_string(i) + "]";
      r.check_map(list[i], key, {"q", "duration"});
      if (!list[i]["q"] || !list[i]["duration"]) r.fail(list[i], key, "needs q and duration");
      points.push_back({r.joints_list(list[i]["q"], key + ".q", n),
                        segment_duration(r, list[i]["duration"], key + ".duration")});
    }
    return Reference::path(start, points);
  }
  for (const char* k : {"q_init", "q_fin", "duration"}) {
    if (!node[k]) r.fail(node, std::string("trajectory.") + k, "missing");
  }
  return Reference::quintic(r.joints_list(node["q_init"], "trajectory.q_init", n),
                            r.joints_list(node["q_fin"], "trajectory.q_fin", n),
                            segment_duration(r, node["duration"], "trajectory.duration"));
}

Gains read_gains(const Reader& r, const YAML::Node& node, int n) {
  r.check_map(node, "gains", {"kp", "ki", "kd", "lambda", "mu"});
  Gains g = Gains::uniform(n, 131.1, 155.0, 200.0, 0.106, 0.99);  // Table 2
  const std::pair<const char*, JointVector*> all[] = {
      {"kp", &g.kp}, {"ki", &g.ki}, {"kd", &g.kd}, {"lambda", &g.lambda}, {"mu", &g.mu}};
  for (const auto& [name, value] : all) {
    const YAML::Node v = node[name];
    if (!v) continue;
    const std::string key = std::string("gains.") + name;
    *value = r.joints(v, key, n);
    for (int i = 0; i < n; ++i) {
      const std::string why = gain_rule_violation(name, (*value)(i));
      if (!why.empty()) r.fail(v, key, why);
    }
  }
  return g;
}

void read_operator(const Reader& r, const YAML::Node& node, OperatorOptions& o,
                   bool& horizon_given) {
  r.check_map(node, "operator", {"method", "definition", "derivative_input", "epsilon", "horizon"});
  if (const YAML::Node m = node["method"]) {
    try {
      o.method = parse_method(r.text(m, "operator.method"));
    } catch (const std::invalid_argument&) {
      r.fail(m, "operator.method", "unknown method '" + m.Scalar() + "' (" + method_names() + ")");
    }
  }
  if (const YAML::Node d = node["definition"]) {
    const std::string v = r.text(d, "operator.definition");
    if (v == "caputo") {
      o.definition = Definition::kCaputo;
    } else if (v == "riemann-liouville" || v == "rl") {
      o.definition = Definition::kRiemannLiouville;
    } else {
      r.fail(d, "operator.definition",
             "unknown definition '" + v + "' (caputo, riemann-liouville)");
    }
  }
  if (const YAML::Node d = node["derivative_input"]) {
    const std::string v = r.text(d, "operator.derivative_input");
    if (v == "velocity") {
      o.derivative_input = DerivativeInput::kVelocity;
    } else if (v == "signal") {
      o.derivative_input = DerivativeInput::kSignal;
    } else {
      r.fail(d, "operator.derivative_input", "expected velocity or signal, got '" + v + "'");
    }
  }
  if (o.derivative_input == DerivativeInput::kVelocity &&
      o.definition == Definition::kRiemannLiouville) {
    r.fail(node, "operator.definition",
           "riemann-liouville needs derivative_input: signal (the velocity path is Caputo)");
  }
  if (const YAML::Node e = node["epsilon"]) {
    o.epsilon = r.positive(e, "operator.epsilon");
    if (o.epsilon < 1e-15 || o.epsilon > 1e-2) {
      r.fail(e, "operator.epsilon", "must be in [1e-15, 1e-2]");
    }
  }
  if (const YAML::Node h = node["horizon"]) {
    o.horizon = r.positive(h, "operator.horizon");
    horizon_given = true;
  }
}

std::vector<TorqueDisturbance> read_disturbances(const Reader& r, const YAML::Node& node, int n,
                                                 double horizon) {
  if (!node.IsSequence()) r.fail(node, "disturbances", "expected a list");
  std::vector<TorqueDisturbance> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node d = node[i];
    const std::string key = "disturbances[" + std::to_string(i) + "]";
    r.check_map(d, key, {"type", "start", "width", "torque"});
    if (!d["type"] || !d["start"] || !d["torque"]) {
      r.fail(d, key, "needs type, start and torque");
    }
    TorqueDisturbance t;
    const std::string type = r.text(d["type"], key + ".type");
    if (type == "pulse") {
      t.shape = DisturbanceShape::kPulse;
      if (!d["width"]) r.fail(d, key + ".width", "missing (a pulse needs a width)");
      t.width = r.positive(d["width"], key + ".width");
    } else if (type == "step") {
      t.shape = DisturbanceShape::kStep;
      if (d["width"]) r.fail(d["width"], key + ".width", "a step has no width");
    } else {
      r.fail(d["type"], key + ".type", "expected pulse or step, got '" + type + "'");
    }
    t.start = r.non_negative(d["start"], key + ".start");
    if (t.start >= horizon) r.fail(d["start"], key + ".start", "outside the horizon");
    t.torque = r.joints_list(d["torque"], key + ".torque", n);
    out.push_back(t);
  }
  return out;
}

// noise[].velocity, velocity_cutoff: how the entry's joints' velocity is measured (clean, or
// the filtered backward difference of the noisy position; disturbance.hpp).
void read_velocity_measurement(const Reader& r, const YAML::Node& d, const std::string& key,
                               double control_period, SensorNoise& s) {
  if (const YAML::Node v = d["velocity"]) {
    const std::string mode = r.text(v, key + ".velocity");
    if (mode == "clean") {
      s.velocity = VelocityMeasurement::kClean;
    } else if (mode == "differentiated") {
      s.velocity = VelocityMeasurement::kDifferentiated;
    } else {
      r.fail(v, key + ".velocity", "expected clean or differentiated, got '" + mode + "'");
    }
  }
  if (const YAML::Node c = d["velocity_cutoff"]) {
    if (s.velocity != VelocityMeasurement::kDifferentiated) {
      r.fail(c, key + ".velocity_cutoff", "only a differentiated velocity is filtered");
    }
    s.velocity_cutoff_hz = r.positive(c, key + ".velocity_cutoff");
    const double nyquist = 0.5 / control_period;
    if (s.velocity_cutoff_hz > nyquist * (1.0 + 1e-12)) {
      std::ostringstream m;
      m << "above the Nyquist frequency " << nyquist << " Hz (1 / (2 control_period)), got "
        << c.Scalar();
      r.fail(c, key + ".velocity_cutoff", m.str());
    }
  }
}

std::vector<SensorNoise> read_noise(const Reader& r, const YAML::Node& node, int n, double horizon,
                                    double control_period) {
  if (!node.IsSequence()) r.fail(node, "noise", "expected a list");
  std::vector<SensorNoise> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node d = node[i];
    const std::string key = "noise[" + std::to_string(i) + "]";
    r.check_map(d, key,
                {"joints", "std", "start", "end", "cutoff_hz", "velocity", "velocity_cutoff"});
    if (!d["joints"] || !d["std"]) r.fail(d, key, "needs joints and std");
    SensorNoise s;
    const YAML::Node j = d["joints"];
    if (!j.IsSequence() || j.size() == 0) {
      r.fail(j, key + ".joints", "expected a list of joint numbers (1-based)");
    }
    for (std::size_t k = 0; k < j.size(); ++k) {
      const long joint = r.integer(j[k], key + ".joints", 1);
      if (joint > n) r.fail(j[k], key + ".joints", "no joint " + std::to_string(joint));
      // A joint twice would draw its noise twice (a different sequence, not more noise).
      if (std::find(s.joints.begin(), s.joints.end(), static_cast<int>(joint - 1)) !=
          s.joints.end()) {
        r.fail(j[k], key + ".joints", "joint " + std::to_string(joint) + " given twice");
      }
      s.joints.push_back(static_cast<int>(joint - 1));
    }
    s.std_dev = r.joints(d["std"], key + ".std", n);
    if ((s.std_dev.array() < 0.0).any()) r.fail(d["std"], key + ".std", "must be >= 0");
    s.start = d["start"] ? r.non_negative(d["start"], key + ".start") : 0.0;
    s.end = d["end"] ? r.positive(d["end"], key + ".end") : horizon;
    if (s.start >= horizon) r.fail(d["start"], key + ".start", "outside the horizon");
    if (s.end > horizon * (1.0 + 1e-12)) r.fail(d["end"], key + ".end", "beyond the horizon");
    if (!(s.end > s.start)) r.fail(d, key, "end must be after start");
    s.cutoff_hz = d["cutoff_hz"] ? r.non_negative(d["cutoff_hz"], key + ".cutoff_hz") : 0.0;
    read_velocity_measurement(r, d, key, control_period, s);
    out.push_back(s);
    // One velocity filter per joint: two differentiated entries must agree on its cut-off.
    const std::string why = velocity_measurement_violation(out, n, control_period);
    if (!why.empty()) {
      const std::size_t colon = why.find(": ");
      r.fail(d["velocity_cutoff"] ? d["velocity_cutoff"] : d, why.substr(0, colon),
             why.substr(colon + 2));
    }
  }
  return out;
}

// anti_windup: {method, tracking_time} (controller.hpp; none, the paper's, by default).
AntiWindup read_anti_windup(const Reader& r, const YAML::Node& node) {
  r.check_map(node, "anti_windup", {"method", "tracking_time"});
  AntiWindup a;
  if (!node["method"]) r.fail(node, "anti_windup.method", "missing (" + anti_windup_names() + ")");
  const YAML::Node m = node["method"];
  try {
    a.method = parse_anti_windup(r.text(m, "anti_windup.method"));
  } catch (const std::invalid_argument&) {
    r.fail(m, "anti_windup.method",
           "unknown method '" + m.Scalar() + "' (" + anti_windup_names() + ")");
  }
  const auto& row = registered_anti_windup()[static_cast<std::size_t>(a.method)];
  if (const YAML::Node t = node["tracking_time"]) {
    if (!row.needs_tracking_time) {
      r.fail(t, "anti_windup.tracking_time",
             "only back-calculation has a tracking time (method is " + m.Scalar() + ")");
    }
    a.tracking_time = r.positive(t, "anti_windup.tracking_time");
  } else if (row.needs_tracking_time) {
    r.fail(node, "anti_windup.tracking_time",
           "missing (" + m.Scalar() + " needs the tracking time T_t, s, > 0)");
  }
  return a;
}

// `key` names the map in messages ("mismatch", "robust.variants[0].mismatch").
PlantMismatch read_mismatch(const Reader& r, const YAML::Node& node, int n,
                            const std::string& key = "mismatch") {
  r.check_map(node, key, {"payload_mass", "payload_com", "link_mass_scale", "friction_scale"});
  PlantMismatch m;
  if (node["payload_mass"])
    m.payload_mass = r.non_negative(node["payload_mass"], key + ".payload_mass");
  if (const YAML::Node c = node["payload_com"]) {
    if (!c.IsSequence() || c.size() != 3) {
      r.fail(c, key + ".payload_com", "expected [x, y, z] in m (tool frame)");
    }
    for (int i = 0; i < 3; ++i) m.payload_com(i) = r.number(c[i], key + ".payload_com");
  }
  if (const YAML::Node s = node["link_mass_scale"]) {
    const JointVector v = r.joints(s, key + ".link_mass_scale", n);
    if (!(v.array() > 0.0).all()) r.fail(s, key + ".link_mass_scale", "factors must be > 0");
    m.link_mass_scale.assign(v.data(), v.data() + n);
  }
  if (const YAML::Node s = node["friction_scale"]) {
    const JointVector v = r.joints(s, key + ".friction_scale", n);
    if (!(v.array() >= 0.0).all()) r.fail(s, key + ".friction_scale", "factors must be >= 0");
    m.friction_scale.assign(v.data(), v.data() + n);
  }
  return m;
}

// [lo, hi] of robust.samples: two finite numbers, lo <= hi (lo == hi fixes the value), lo >=
// `min` (`strict`: lo > min).
std::pair<double, double> read_range(const Reader& r, const YAML::Node& node,
                                     const std::string& key, double min, bool strict,
                                     const std::string& what) {
  if (!node.IsSequence() || node.size() != 2) r.fail(node, key, "expected [lo, hi]");
  const double lo = r.number(node[0], key + "[0]"), hi = r.number(node[1], key + "[1]");
  if (lo > hi) {
    r.fail(node, key,
           "lo > hi (got [" + node[0].Scalar() + ", " + node[1].Scalar() + "]; expected lo <= hi)");
  }
  if (strict ? !(lo > min) : lo < min) r.fail(node, key, what + ", got lo = " + node[0].Scalar());
  return {lo, hi};
}

RobustSamples read_samples(const Reader& r, const YAML::Node& node) {
  const std::string key = "robust.samples";
  r.check_map(
      node, key,
      {"count", "seed", "payload_mass", "payload_com", "link_mass_scale", "friction_scale"});
  RobustSamples s;
  if (!node["count"]) r.fail(node, key + ".count", "missing (how many plants to draw)");
  const YAML::Node c = node["count"];
  const double count = r.number(c, key + ".count");
  if (count != std::floor(count) || count < 1.0 || count > kMaxRobustSamples) {
    r.fail(c, key + ".count",
           "expected an integer in 1.." + std::to_string(kMaxRobustSamples) +
               " (each sample multiplies the cost of every candidate), got " + c.Scalar());
  }
  s.count = static_cast<int>(count);
  if (node["seed"]) s.seed = static_cast<std::uint64_t>(r.integer(node["seed"], key + ".seed", 0));
  if (const YAML::Node m = node["payload_mass"]) {
    s.payload_mass =
        read_range(r, m, key + ".payload_mass", 0.0, false, "a payload mass must be >= 0 kg");
  }
  if (const YAML::Node m = node["payload_com"]) {
    if (!m.IsSequence() || m.size() != 3) {
      r.fail(m, key + ".payload_com", "expected [[lo, hi], [lo, hi], [lo, hi]] (x, y, z in m)");
    }
    std::array<std::pair<double, double>, 3> com{};
    for (std::size_t k = 0; k < 3; ++k) {
      com[k] = read_range(r, m[k], key + ".payload_com[" + std::to_string(k) + "]",
                          -std::numeric_limits<double>::infinity(), false, "");
    }
    s.payload_com = com;
  }
  if (const YAML::Node m = node["link_mass_scale"]) {
    s.link_mass_scale =
        read_range(r, m, key + ".link_mass_scale", 0.0, true, "mass factors must be > 0");
  }
  if (const YAML::Node m = node["friction_scale"]) {
    s.friction_scale =
        read_range(r, m, key + ".friction_scale", 0.0, false, "friction factors must be >= 0");
  }
  return s;
}

// Drawn robust.samples JIT-compiled at most (the rest run the templated algorithms).
constexpr std::size_t kMaxCompiledSamples = 16;

// robust: {aggregate, alpha, variants: [{name, mismatch}], samples: {...}} — the tuner's
// robust objective (fopid/scenario.hpp RobustObjective); each variant's plant is built here,
// once: plant_of(mismatch, drawn) (drawn: a sample of robust.samples).
// A plant to build: the dynamics of a modified chain, its notes (the JIT's "compiling" line,
// fallbacks) written to the stream given.
using PlantBuild = std::function<DynamicsPtr(std::ostream* notes)>;

// plant_of(mismatch, drawn) -> PlantBuild; notes_out: where the builds' notes go (may be null).
template <class PlantOf>
RobustObjective read_robust(const Reader& r, const YAML::Node& node, int n,
                            const DynamicsPtr& model, const PlantOf& plant_of,
                            std::ostream* notes_out) {
  r.check_map(node, "robust", {"aggregate", "alpha", "variants", "samples"});
  RobustObjective o;
  if (const YAML::Node a = node["aggregate"]) {
    const std::optional<RobustAggregate> parsed =
        parse_robust_aggregate(r.text(a, "robust.aggregate"));
    if (!parsed) {
      r.fail(a, "robust.aggregate", "unknown aggregate '" + a.Scalar() + "' (mean, worst, cvar)");
    }
    o.aggregate = *parsed;
  }
  if (o.aggregate == RobustAggregate::kCvar) {
    if (!node["alpha"]) r.fail(node, "robust.alpha", "missing (cvar needs alpha in (0, 1))");
    o.alpha = r.number(node["alpha"], "robust.alpha");
    if (!(o.alpha > 0.0 && o.alpha < 1.0)) {
      r.fail(node["alpha"], "robust.alpha",
             "must lie in (0, 1) for cvar (the tail is the worst 1 − alpha share), got " +
                 node["alpha"].Scalar());
    }
  } else if (node["alpha"]) {
    r.fail(node["alpha"], "robust.alpha",
           "only the cvar aggregate has an alpha (aggregate is " + to_string(o.aggregate) + ")");
  }
  std::vector<std::pair<std::string, PlantMismatch>> plants;
  std::vector<YAML::Node> where;
  std::vector<bool> drawn_plant;  // per plant: drawn from robust.samples
  std::set<std::string> names;
  if (const YAML::Node v = node["variants"]) {
    if (!v.IsSequence()) r.fail(v, "robust.variants", "expected a list of {name, mismatch}");
    for (std::size_t k = 0; k < v.size(); ++k) {
      const std::string key = "robust.variants[" + std::to_string(k) + "]";
      r.check_map(v[k], key, {"name", "mismatch"});
      const std::string name =
          v[k]["name"] ? r.text(v[k]["name"], key + ".name") : "variant_" + std::to_string(k + 1);
      if (!names.insert(name).second) r.fail(v[k], key + ".name", "duplicate name '" + name + "'");
      PlantMismatch m;
      if (v[k]["mismatch"]) m = read_mismatch(r, v[k]["mismatch"], n, key + ".mismatch");
      plants.emplace_back(name, m);
      where.push_back(v[k]);
      drawn_plant.push_back(false);
    }
  }
  if (const YAML::Node s = node["samples"]) {
    o.samples = read_samples(r, s);
    const std::vector<PlantMismatch> drawn = draw_plant_samples(*o.samples, n);
    for (std::size_t k = 0; k < drawn.size(); ++k) {
      const std::string name = "sample_" + std::to_string(k + 1);
      if (!names.insert(name).second) {
        r.fail(s, "robust.samples", "a listed variant is already named '" + name + "'");
      }
      plants.emplace_back(name, drawn[k]);
      where.push_back(s);
      drawn_plant.push_back(true);
    }
  }
  if (plants.empty()) {
    r.fail(node["variants"] ? node["variants"] : node, "robust.variants",
           "empty: give at least one variant or robust.samples");
  }
  // The plants with a mismatch are built concurrently, one per core: each JIT-compiles its
  // modified chain, a compiler process of about a second (2 DoF) to a few (6 DoF), and ten
  // plants one after another kept a user waiting 15 s before the first simulation. plant_of
  // is called here in the variants' order (it decides which samples are compiled); the builds
  // it returns run in parallel, each writing its notes to its own buffer; notes and errors are
  // then reported in the variants' order, as if the plants had been built one after another.
  std::vector<PlantBuild> builds(plants.size());
  std::size_t to_build = 0;
  for (std::size_t k = 0; k < plants.size(); ++k) {
    if (!plants[k].second.any()) continue;
    ++to_build;
    try {
      builds[k] = plant_of(plants[k].second, drawn_plant[k]);
    } catch (const std::exception& e) {
      r.fail(where[k], "robust (variant '" + plants[k].first + "')", e.what());
    }
  }
  std::vector<DynamicsPtr> built(plants.size());
  std::vector<std::exception_ptr> failed(plants.size());
  std::vector<std::ostringstream> notes(plants.size());
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t k = next++; k < plants.size(); k = next++) {
      if (!builds[k]) continue;
      try {
        built[k] = builds[k](&notes[k]);
      } catch (...) {
        failed[k] = std::current_exception();
      }
    }
  };
  const std::size_t workers =
      std::min<std::size_t>(std::max(1u, std::thread::hardware_concurrency()), to_build);
  std::vector<std::thread> pool;
  for (std::size_t w = 1; w < workers; ++w) {
    try {
      pool.emplace_back(work);
    } catch (const std::system_error&) {
      break;  // out of threads: the ones started (and this one) take every job, as fewer would
    }
  }
  work();
  for (std::thread& t : pool) t.join();
  for (std::size_t k = 0; k < plants.size(); ++k) {
    PlantVariant pv;
    pv.name = plants[k].first;
    pv.mismatch = plants[k].second;
    pv.plant = model;
    if (builds[k]) {
      if (notes_out != nullptr) *notes_out << notes[k].str();
      try {
        if (failed[k]) std::rethrow_exception(failed[k]);
        pv.plant = built[k];
      } catch (const JitFailure&) {
        throw;  // not bad input (exit 1), as for the model
      } catch (const std::exception& e) {
        r.fail(where[k], "robust (variant '" + pv.name + "')", e.what());
      }
    }
    o.variants.push_back(std::move(pv));
  }
  return o;
}

// tuning: {bounds: {kp: [lo, hi], ki: ..., kd: ..., lambda: ..., mu: ...}} — the search box of
// `fopid tune` (the command line's --bounds overrides it per gain).
TuningBounds read_tuning(const Reader& r, const YAML::Node& node) {
  r.check_map(node, "tuning", {"bounds"});
  TuningBounds t;
  const YAML::Node b = node["bounds"];
  if (!b) return t;
  r.check_map(b, "tuning.bounds", {"kp", "ki", "kd", "lambda", "mu"});
  for (std::size_t k = 0; k < TuningBounds::kNames.size(); ++k) {
    const std::string name(TuningBounds::kNames[k]);
    const YAML::Node v = b[name];
    if (!v) continue;
    const std::string key = "tuning.bounds." + name;
    if (!v.IsSequence() || v.size() != 2) r.fail(v, key, "expected [lo, hi]");
    const double lo = r.number(v[0], key + "[0]"), hi = r.number(v[1], key + "[1]");
    const std::string why = tuning_bound_violation(name, lo, hi);
    if (!why.empty()) r.fail(v, key, why + ", got [" + v[0].Scalar() + ", " + v[1].Scalar() + "]");
    t.range[k] = std::make_pair(lo, hi);
  }
  return t;
}

void check_step_sizes(const Reader& r, const YAML::Node& root, const Scenario& sc) {
  const double ratio = sc.control_period / sc.integration_step;
  if (sc.integration_step > sc.control_period * (1.0 + 1e-12) ||
      std::abs(ratio - std::round(ratio)) > 1e-9 * ratio) {
    r.fail(root["integration_step"] ? root["integration_step"] : root, "integration_step",
           "must divide control_period (" + std::to_string(sc.control_period) + " s)");
  }
  if (sc.horizon < sc.control_period)
    r.fail(root["horizon"], "horizon", "shorter than one control period");
  if (sc.horizon / sc.control_period > 1e8) {
    r.fail(root["horizon"], "horizon", "more than 1e8 control steps");
  }
  if (sc.horizon / sc.integration_step > 1e8) {
    r.fail(root["integration_step"] ? root["integration_step"] : root, "integration_step",
           "more than 1e8 RK4 steps over the horizon");
  }
}

}  // namespace

namespace {

Scenario parse_unchecked(const std::string& yaml, const std::string& source_name,
                         const std::filesystem::path& base_dir, const LoadOptions& options) {
  const Reader r{source_name};
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    std::ostringstream s;
    s << source_name << ":" << e.mark.line + 1 << ":" << e.mark.column + 1 << ": " << e.msg;
    throw ScenarioError(s.str());
  }
  // The whole document: a scenario is a map of the keys below.
  if (root.IsNull()) {
    throw ScenarioError(source_name + ": is empty; expected a scenario (a YAML map of keys)");
  }
  if (!root.IsMap()) {
    r.fail(root, "scenario",
           std::string("expected a map of keys, got a ") + (root.IsSequence() ? "list"
                                                            : root.IsScalar() ? "single value"
                                                                              : "node"));
  }
  r.check_map(root, "", {"name",           "model",
                         "model_options",  "trajectory",
                         "initial_offset", "initial_velocity",
                         "armature",       "horizon",
                         "control_period", "integration_step",
                         "limits",         "gains",
                         "operator",       "friction",
                         "disturbances",   "noise",
                         "seed",           "mismatch",
                         "divergence",     "output",
                         "anti_windup",    "tuning",
                         "robust"});
  Scenario sc;
  sc.name = root["name"] ? r.text(root["name"], "name")
                         : std::filesystem::path(source_name).stem().string();
  if (!root["model"]) r.fail(root, "model", "missing");
  sc.model_path = resolve_model(r, root["model"], base_dir, options);
  DynamicsOptions dynamics = options.dynamics;
  if (root["model_options"]) dynamics.chain = read_model_options(r, root["model_options"]);
  try {
    sc.model = make_dynamics(sc.model_path, dynamics);
  } catch (const JitFailure&) {
    throw;  // not bad input: the JIT was forced and cannot run here (exit 1)
  } catch (const std::exception& e) {
    // The message names the element (a joint a lock names, a link); model_options' locks are
    // urdf2dyn's --lock, and the message says so.
    r.fail(root["model"], "model", e.what());
  }
  sc.notes.push_back("model " + sc.model_path.filename().string() + ": " +
                     sc.model->info().implementation + " dynamics");
  const int n = sc.dof();

  if (!root["trajectory"]) r.fail(root, "trajectory", "missing");
  try {
    sc.reference = read_trajectory(r, root["trajectory"], n);
  } catch (const std::invalid_argument& e) {
    r.fail(root["trajectory"], "trajectory", e.what());
  }
  sc.initial_offset = root["initial_offset"] ? r.joints(root["initial_offset"], "initial_offset", n)
                                             : JointVector::Zero(n);
  sc.initial_velocity = root["initial_velocity"]
                            ? r.joints(root["initial_velocity"], "initial_velocity", n)
                            : JointVector::Zero(n);
  sc.armature = root["armature"] ? r.joints(root["armature"], "armature", n) : JointVector::Zero(n);
  if ((sc.armature.array() < 0.0).any()) r.fail(root["armature"], "armature", "must be >= 0");
  if (root["horizon"]) sc.horizon = r.positive(root["horizon"], "horizon");
  if (root["control_period"])
    sc.control_period = r.positive(root["control_period"], "control_period");
  sc.integration_step = sc.control_period;
  if (root["integration_step"]) {
    sc.integration_step = r.positive(root["integration_step"], "integration_step");
  }
  check_step_sizes(r, root, sc);

  sc.effort_limit = sc.model->info().effort_limit;
  if (const YAML::Node l = root["limits"]) {
    r.check_map(l, "limits", {"effort"});
    if (l["effort"]) sc.effort_limit = r.joints(l["effort"], "limits.effort", n);
    if (!(sc.effort_limit.array() > 0.0).all()) {
      r.fail(l["effort"] ? l["effort"] : l, "limits.effort", "every limit must be > 0");
    }
  } else if (!(sc.effort_limit.array() > 0.0).all()) {
    r.fail(root["model"], "model",
           "the URDF gives no effort limit for some joint; set limits.effort");
  }

  sc.gains = root["gains"] ? read_gains(r, root["gains"], n)
                           : Gains::uniform(n, 131.1, 155.0, 200.0, 0.106, 0.99);
  sc.operators.control_period = sc.control_period;
  bool operator_horizon_given = false;
  if (root["operator"]) read_operator(r, root["operator"], sc.operators, operator_horizon_given);
  if (!operator_horizon_given) {
    sc.operators.horizon = sc.horizon + sc.control_period;
  } else if (sc.operators.horizon < sc.horizon) {
    r.fail(root["operator"]["horizon"], "operator.horizon",
           "shorter than the simulated horizon (the soe kernel would be inaccurate)");
  }
  try {  // method-specific limits (e.g. the Oustaloup band below Nyquist)
    for (int i = 0; i < n; ++i) {
      validate(OperatorSpec{.kind = OperatorKind::kIntegral,
                            .order = sc.gains.lambda(i),
                            .method = sc.operators.method,
                            .step = sc.control_period,
                            .horizon = sc.operators.horizon,
                            .epsilon = sc.operators.epsilon});
      validate(OperatorSpec{.kind = OperatorKind::kDerivative,
                            .order = sc.gains.mu(i),
                            .method = sc.operators.method,
                            .step = sc.control_period,
                            .horizon = sc.operators.horizon,
                            .epsilon = sc.operators.epsilon,
                            .definition = sc.operators.definition});
    }
  } catch (const std::invalid_argument& e) {
    r.fail(root["operator"] ? root["operator"] : root, "operator", e.what());
  }
  // The full-memory methods sum the whole history at every step: a run of N control steps costs
  // N²/2 multiply-adds per operator, two per joint, where soe costs its ~50 modes per step. A
  // long horizon then makes every simulation slow without any error; say so where it runs
  // into seconds (about 1e10 multiply-adds: docs/robustness.md gives 1000 s at 1 ms, 6e12 of
  // them, as about 10 min).
  const Method method = sc.operators.method;
  if ((method == Method::kDirect || method == Method::kGrunwaldLetnikov) &&
      options.dynamics.notes != nullptr) {
    const double steps = std::floor(sc.horizon / sc.control_period + 0.5);
    const double work = static_cast<double>(n) * steps * steps;
    if (work > 1e10) {
      const YAML::Node at = root["operator"]["method"];
      const YAML::Mark mark = at.Mark();
      std::ostringstream w;
      w.precision(1);
      w << "warning: " << source_name;
      if (!mark.is_null()) w << ":" << mark.line + 1 << ":" << mark.column + 1;
      w << ": operator.method: " << at.Scalar() << " sums the whole history at every step: about "
        << std::scientific << work
        << " multiply-adds per simulation (N² per joint, N = " << std::fixed << std::setprecision(0)
        << steps
        << " control steps); soe, the default, keeps about 50 modes per operator instead\n";
      *options.dynamics.notes << w.str();
    }
  }

  if (const YAML::Node f = root["friction"]) {
    r.check_map(f, "friction", {"plant", "compensate", "velocity_scale"});
    if (f["plant"]) sc.friction.plant = r.boolean(f["plant"], "friction.plant");
    if (f["compensate"]) sc.friction.compensate = r.boolean(f["compensate"], "friction.compensate");
    if (f["velocity_scale"]) {
      sc.friction.velocity_scale = r.non_negative(f["velocity_scale"], "friction.velocity_scale");
    }
  }
  if (root["disturbances"]) {
    sc.disturbances = read_disturbances(r, root["disturbances"], n, sc.horizon);
  }
  if (root["noise"]) sc.noise = read_noise(r, root["noise"], n, sc.horizon, sc.control_period);
  if (root["anti_windup"]) sc.anti_windup = read_anti_windup(r, root["anti_windup"]);
  if (root["seed"]) sc.seed = static_cast<std::uint64_t>(r.integer(root["seed"], "seed", 0));
  if (const YAML::Node d = root["divergence"]) {
    r.check_map(d, "divergence", {"error_bound", "penalty"});
    if (d["error_bound"])
      sc.divergence.error_bound = r.positive(d["error_bound"], "divergence.error_bound");
    if (d["penalty"]) sc.divergence.penalty = r.positive(d["penalty"], "divergence.penalty");
  }
  if (const YAML::Node o = root["output"]) {
    r.check_map(o, "output", {"decimation"});
    if (o["decimation"]) {
      const long decimation = r.integer(o["decimation"], "output.decimation", 1);
      if (decimation > std::numeric_limits<int>::max()) {
        r.fail(o["decimation"], "output.decimation",
               "must be at most " + std::to_string(std::numeric_limits<int>::max()));
      }
      sc.output_decimation = static_cast<int>(decimation);
    }
  }

  if (const YAML::Node t = root["tuning"]) sc.tuning_bounds = read_tuning(r, t);

  // A plant with a mismatch runs the modified chain's generated code, JIT-compiled as for a
  // model that is not compiled in (make_chain_dynamics: a compile of a few seconds once per
  // plant, cached; several times faster than the templated algorithms, which remain the
  // fallback), except robust.samples beyond kMaxCompiledSamples: those run the templated
  // algorithms, so that thousands of drawn plants do not mean thousands of compiles.
  std::optional<rdyn::Chain> nominal_chain;
  const auto plant_of = [&](const PlantMismatch& mismatch, bool compile) {
    if (!nominal_chain) nominal_chain = rdyn::load_chain(sc.model_path, dynamics.chain);
    const rdyn::Chain changed = apply_mismatch(*nominal_chain, mismatch);
    return compile ? make_chain_dynamics(changed, sc.model_path, dynamics)
                   : make_templated_dynamics(changed);
  };
  sc.plant = sc.model;
  if (const YAML::Node m = root["mismatch"]) {
    sc.mismatch = read_mismatch(r, m, n);
    if (sc.mismatch.any()) {
      try {
        sc.plant = plant_of(sc.mismatch, true);
      } catch (const JitFailure&) {
        throw;  // not bad input (exit 1), as for the model
      } catch (const std::exception& e) {
        r.fail(m, "mismatch", e.what());
      }
      sc.notes.push_back("plant: " + sc.plant->info().code_source +
                         " dynamics on the modified chain (mismatch)");
    }
  }
  if (const YAML::Node rb = root["robust"]) {
    if (sc.mismatch.any()) {
      r.fail(rb, "robust",
             "cannot be combined with a top-level mismatch (each variant gives its own, from the "
             "nominal model)");
    }
    std::size_t drawn = 0;
    const auto build_of = [&](const PlantMismatch& mismatch, bool sample) -> PlantBuild {
      if (!nominal_chain) nominal_chain = rdyn::load_chain(sc.model_path, dynamics.chain);
      const bool compile = !sample || ++drawn <= kMaxCompiledSamples;
      return [changed = apply_mismatch(*nominal_chain, mismatch), compile, &sc,
              &dynamics](std::ostream* notes) {
        DynamicsOptions own = dynamics;
        own.notes = notes;
        return compile ? make_chain_dynamics(changed, sc.model_path, own)
                       : make_templated_dynamics(changed);
      };
    };
    sc.robust = read_robust(r, rb, n, sc.model, build_of, dynamics.notes);
    sc.notes.push_back("robust objective: " + std::to_string(sc.robust.variants.size()) +
                       " plant variants, aggregate " + to_string(sc.robust.aggregate));
  }
  validate(sc);
  return sc;
}

}  // namespace

// The API boundary: whatever yaml-cpp, std or the model loaders throw leaves as ScenarioError
// (the contract of scenario.hpp), with the position when yaml-cpp knows it. Only bad_alloc
// passes: it is no property of the input a caller could correct.
Scenario parse_scenario(const std::string& yaml, const std::string& source_name,
                        const std::filesystem::path& base_dir, const LoadOptions& options) {
  try {
    return parse_unchecked(yaml, source_name, base_dir, options);
  } catch (const ScenarioError&) {
    throw;
  } catch (const JitFailure&) {
    throw;  // the JIT was forced and cannot run here: no property of the input (exit 1)
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const YAML::Exception& e) {
    std::ostringstream s;
    s << source_name;
    if (!e.mark.is_null()) s << ":" << e.mark.line + 1 << ":" << e.mark.column + 1;
    s << ": " << e.msg;
    throw ScenarioError(s.str());
  } catch (const std::exception& e) {
    throw ScenarioError(source_name + ": " + e.what());
  }
}

Scenario load_scenario(const std::filesystem::path& path, const LoadOptions& options,
                       std::string* text) {
  std::string yaml;
  try {
    yaml = rdyn::read_file(path);
  } catch (const std::exception& e) {
    throw ScenarioError(e.what());
  }
  Scenario sc = parse_scenario(
      yaml, path.string(),
      path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path(), options);
  sc.source = path;
  if (text != nullptr) *text = std::move(yaml);
  return sc;
}

}  // namespace fopid
