// fopid._fopid: the Python bindings (pybind11) of the dynamics, the simulator, the feasibility
// check and the tuner. The API and its conventions are documented in docs/python.md; the
// package python/fopid/__init__.py re-exports everything defined here.
//
// Conventions
//   * Arrays in: anything numpy.asarray accepts with a real dtype (int, uint, float), of exactly
//     the expected shape, every entry finite; otherwise ValueError naming the argument.
//     Arrays out: new float64 numpy arrays (C order), SI units as in fopid/dynamics.hpp.
//   * Errors: ScenarioError, rdyn::ModelError and std::invalid_argument become ValueError with
//     the message the `fopid` command prints after "error: ".
//   * simulate, check and tune release the GIL while they compute; URDF and scenario loading
//     is serialised by one lock (urdfdom's console_bridge handler is process-wide, see
//     rdyn/urdf_chain.hpp), so Python threads may call them concurrently.
//   * tune runs on a thread of its own while the calling thread polls for signals (Ctrl-C)
//     every 20 ms (run_interruptible): a pending KeyboardInterrupt sets the global stage's and
//     the refinement's stop flag, the run ends at its next iteration boundary or simulation,
//     then it is raised.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "fopid/cli.hpp"
#include "fopid/dynamics.hpp"
#include "fopid/scenario.hpp"
#include "fopid/simulator.hpp"
#include "fopid/tuner/parallel.hpp"
#include "fopid/tuner/tune.hpp"
#include "rdyn/urdf_chain.hpp"

namespace py = pybind11;

namespace {

using fopid::JointMatrix;
using fopid::JointVector;

std::mutex& load_mutex() {
  static std::mutex m;
  return m;
}

// ---------------------------------------------------------------------------------------------
// Arrays

// `obj` as a C-ordered float64 array with a real dtype and finite entries; ValueError naming
// `name` otherwise. Shapes are checked by the callers.
py::array_t<double> real_array(const py::handle& obj, const std::string& name) {
  py::object array;
  try {
    array = py::module_::import("numpy").attr("asarray")(obj);
  } catch (const py::error_already_set&) {
    throw py::value_error(name + ": not a numeric array");
  }
  const std::string kind = py::str(array.attr("dtype").attr("kind"));
  if (kind != "f" && kind != "i" && kind != "u") {
    throw py::value_error(name + ": expected real numbers, got dtype " +
                          std::string(py::str(array.attr("dtype"))));
  }
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!a) throw py::value_error(name + ": cannot be converted to float64");
  const double* data = a.data();
  for (py::ssize_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(data[i])) {
      throw py::value_error(name + ": entries must be finite (found " +
                            std::string(py::str(py::float_(data[i]))) + ")");
    }
  }
  return a;
}

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) {
    s += std::to_string(a.shape(d));
    s += (a.ndim() == 1 ? "," : (d + 1 < a.ndim() ? ", " : ""));
  }
  return s + ")";
}

// A vector of exactly n entries.
JointVector to_vector(const py::handle& obj, int n, const std::string& name) {
  const py::array_t<double> a = real_array(obj, name);
  if (a.ndim() != 1 || a.shape(0) != n) {
    throw py::value_error(name + ": expected shape (" + std::to_string(n) + ",), got " +
                          shape_text(a));
  }
  JointVector v(n);
  for (int i = 0; i < n; ++i) v(i) = a.data()[i];
  return v;
}

py::array_t<double> to_numpy(const JointVector& v) {
  py::array_t<double> a(v.size());
  for (int i = 0; i < v.size(); ++i) a.mutable_data()[i] = v(i);
  return a;
}

py::array_t<double> to_numpy(const JointMatrix& m) {
  py::array_t<double> a({m.rows(), m.cols()});
  for (int i = 0; i < m.rows(); ++i) {
    for (int j = 0; j < m.cols(); ++j) a.mutable_at(i, j) = m(i, j);
  }
  return a;
}

py::array bool_array(const std::vector<bool>& v) {
  py::array_t<bool> a(static_cast<py::ssize_t>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) a.mutable_data()[i] = v[i];
  return a;
}

// Large finite inputs can overflow (q̇² terms): refuse rather than hand back inf or NaN.
template <class Derived>
void require_finite(const Eigen::MatrixBase<Derived>& m, const char* what) {
  if (!m.allFinite()) {
    throw py::value_error(std::string(what) +
                          ": the result is not finite (inputs too large for double)");
  }
}

// ---------------------------------------------------------------------------------------------
// Model

// lock={name: value} as ChainOptions::locks (urdf2dyn's --lock); with the GIL.
std::map<std::string, double> to_locks(const py::object& lock) {
  std::map<std::string, double> out;
  if (lock.is_none()) return out;
  if (!py::isinstance<py::dict>(lock)) {
    throw py::value_error("lock: expected a dict {joint name: value}, got " +
                          std::string(py::str(lock.get_type().attr("__name__"))));
  }
  for (const auto& [key, value] : lock.cast<py::dict>()) {
    if (!py::isinstance<py::str>(key)) throw py::value_error("lock: joint names must be str");
    const std::string name = key.cast<std::string>();
    double v = 0.0;
    try {
      v = value.cast<double>();
    } catch (const py::cast_error&) {
      throw py::value_error("lock['" + name + "']: expected a number");
    }
    if (!std::isfinite(v)) throw py::value_error("lock['" + name + "']: must be finite");
    out.emplace(name, v);
  }
  return out;
}

class Model {
 public:
  Model(const std::filesystem::path& urdf, const std::optional<std::string>& root,
        const std::optional<std::string>& tip, const py::object& lock, bool templated,
        bool allow_nonphysical_inertia) {
    rdyn::ChainOptions chain_options;
    chain_options.root = root.value_or("");
    chain_options.tip = tip.value_or("");
    chain_options.locks = to_locks(lock);
    chain_options.allow_nonphysical_inertia = allow_nonphysical_inertia;
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> guard(load_mutex());
    // load_chain refuses a missing or non-regular file with a ModelError naming it (what
    // urdf2dyn reports); make_dynamics would only say that reading failed.
    if (!std::filesystem::is_regular_file(urdf)) rdyn::load_chain(urdf);
    fopid::DynamicsOptions options;
    options.allow_generated = !templated;
    options.notes = &std::cerr;  // the JIT's "compiling" line, or its fallback warning
    // A chain other than the URDF's default one (root, tip, locks) is not the compiled-in
    // code's: make_dynamics then JIT-compiles it (or runs the templated algorithms).
    options.chain = chain_options;
    dynamics_ = fopid::make_dynamics(urdf, options);
  }

  int dof() const { return dynamics_->dof(); }
  const fopid::DynamicsInfo& info() const { return dynamics_->info(); }

  py::array_t<double> mass_matrix(const py::handle& q) const {
    JointMatrix M;
    JointVector b;
    dynamics_->mass_and_bias(to_vector(q, dof(), "q"), JointVector::Zero(dof()), M, b);
    require_finite(M, "mass_matrix");
    return to_numpy(M);
  }

  py::array_t<double> bias(const py::handle& q, const py::handle& qd) const {
    JointMatrix M;
    JointVector b;
    dynamics_->mass_and_bias(to_vector(q, dof(), "q"), to_vector(qd, dof(), "qd"), M, b);
    require_finite(b, "bias");
    return to_numpy(b);
  }

  py::array_t<double> gravity(const py::handle& q) const {
    JointVector g;
    dynamics_->gravity(to_vector(q, dof(), "q"), g);
    require_finite(g, "gravity");
    return to_numpy(g);
  }

  py::array_t<double> coriolis_matrix(const py::handle& q, const py::handle& qd) const {
    JointMatrix C;
    dynamics_->coriolis_matrix(to_vector(q, dof(), "q"), to_vector(qd, dof(), "qd"), C);
    require_finite(C, "coriolis_matrix");
    return to_numpy(C);
  }

  py::array_t<double> inverse_dynamics(const py::handle& q, const py::handle& qd,
                                       const py::handle& qdd) const {
    JointVector tau;
    dynamics_->inverse_dynamics(to_vector(q, dof(), "q"), to_vector(qd, dof(), "qd"),
                                to_vector(qdd, dof(), "qdd"), tau);
    require_finite(tau, "inverse_dynamics");
    return to_numpy(tau);
  }

  py::array_t<double> friction(const py::handle& qd, double velocity_scale) const {
    if (!std::isfinite(velocity_scale) || velocity_scale < 0.0) {
      throw py::value_error("velocity_scale: must be finite and >= 0 (rad/s)");
    }
    JointVector f;
    dynamics_->friction(to_vector(qd, dof(), "qd"), velocity_scale, f);
    require_finite(f, "friction");
    return to_numpy(f);
  }

 private:
  fopid::DynamicsPtr dynamics_;
};

// The Model behind `self`. Model.__new__ without __init__ makes an instance whose C++ object
// was never constructed: pybind11 would hand the methods uninitialised memory (it allocates the
// value lazily), and calling into it would crash the interpreter.
const Model& live(const py::handle& self) {
  if (!py::isinstance<Model>(self)) throw py::type_error("expected a fopid.Model");
  auto* instance = reinterpret_cast<py::detail::instance*>(self.ptr());
  const py::detail::value_and_holder v_h =
      instance->get_value_and_holder(py::detail::get_type_info(typeid(Model)));
  if (!v_h || !v_h.holder_constructed()) {
    throw py::type_error("fopid.Model: not initialised; create it with fopid.Model(urdf)");
  }
  return *v_h.value_ptr<Model>();
}

// ---------------------------------------------------------------------------------------------
// Scenarios: a YAML path, or a dict written out as YAML text

struct ScenarioInput {
  std::optional<std::filesystem::path> path;  // a file, or
  std::string text;                           // YAML made from a dict
};

// A file name from str or os.PathLike; a NUL inside is refused (the OS would cut the name
// there and open another file).
std::filesystem::path path_from(const py::handle& obj, const std::string& what) {
  const std::string name = py::module_::import("os").attr("fspath")(obj).cast<std::string>();
  if (name.find('\0') != std::string::npos) {
    throw py::value_error(what + ": a file name cannot contain a NUL character");
  }
  return name;
}

// Numbers in full precision (17 significant digits round-trip a double); YAML's spellings of
// the non-finite values, so that the scenario loader refuses them with its own message.
std::string float_text(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  std::string s = buffer;
  // Keep it a float in YAML's eyes ("2" would be an int; the loader accepts both, but the
  // emitted text then says what the caller passed).
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// "scenario" or "scenario.trajectory.q_fin[1]", for messages.
std::string label(const std::string& where) {
  return where.empty() ? "scenario" : "scenario." + where;
}

void emit(YAML::Emitter& out, const py::handle& obj, const std::string& where, int depth) {
  // Nesting this deep is a cycle (a dict containing itself) or a mistake, never a scenario.
  if (depth > 64) throw py::value_error(label(where) + ": nested too deeply");
  if (obj.is_none()) {
    out << YAML::Null;
  } else if (py::isinstance<py::bool_>(obj) ||
             py::isinstance(obj, py::module_::import("numpy").attr("bool_"))) {
    out << (obj.cast<bool>() ? "true" : "false");
  } else if (py::isinstance<py::str>(obj)) {
    const std::string text = obj.cast<std::string>();
    // YAML cannot hold a NUL: the text would be cut there (a file name, another file).
    if (text.find('\0') != std::string::npos) {
      throw py::value_error(label(where) + ": contains a NUL character");
    }
    out << YAML::DoubleQuoted << text;
  } else if (py::isinstance<py::dict>(obj)) {
    out << YAML::BeginMap;
    for (const auto& item : obj.cast<py::dict>()) {
      if (!py::isinstance<py::str>(item.first)) {
        throw py::value_error(label(where) + ": keys must be strings, got " +
                              std::string(py::repr(item.first)));
      }
      const std::string key = item.first.cast<std::string>();
      out << YAML::Key << YAML::DoubleQuoted << key << YAML::Value;
      emit(out, item.second, where.empty() ? key : where + "." + key, depth + 1);
    }
    out << YAML::EndMap;
  } else if (py::hasattr(obj, "__fspath__")) {
    out << YAML::DoubleQuoted << path_from(obj, label(where)).string();
  } else if (py::hasattr(obj, "tolist")) {  // numpy arrays and scalars: as Python values
    emit(out, obj.attr("tolist")(), where, depth + 1);
  } else if (py::isinstance<py::int_>(obj)) {
    out << std::string(py::str(obj));
  } else if (py::isinstance<py::float_>(obj)) {
    out << float_text(obj.cast<double>());
  } else if (py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj)) {
    out << YAML::Flow << YAML::BeginSeq;
    std::size_t i = 0;
    for (const auto& item : obj) {
      emit(out, item, where + "[" + std::to_string(i++) + "]", depth + 1);
    }
    out << YAML::EndSeq;
  } else {
    throw py::value_error(label(where) + ": cannot be written as YAML (" +
                          std::string(py::str(obj.get_type().attr("__name__"))) + ")");
  }
}

std::string dict_to_yaml(const py::dict& d) {
  YAML::Emitter out;
  emit(out, d, "", 0);
  if (!out.good()) throw py::value_error("scenario: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

ScenarioInput scenario_input(const py::handle& scenario) {
  ScenarioInput in;
  if (py::isinstance<py::dict>(scenario)) {
    in.text = dict_to_yaml(scenario.cast<py::dict>());
  } else if (py::isinstance<py::str>(scenario) || py::hasattr(scenario, "__fspath__")) {
    in.path = path_from(scenario, "scenario");
  } else {
    throw py::value_error("scenario: expected a YAML file path or a dict, got " +
                          std::string(py::str(scenario.get_type().attr("__name__"))));
  }
  return in;
}

// Without the GIL.
fopid::Scenario load(const ScenarioInput& in, bool templated) {
  const std::lock_guard<std::mutex> guard(load_mutex());
  fopid::LoadOptions options;  // silent: notes stay in Scenario::notes
  options.dynamics.allow_generated = !templated;
  if (in.path) return fopid::load_scenario(*in.path, options);
  // Relative model paths of a dict resolve against the working directory (then models/).
  return fopid::parse_scenario(in.text, "<scenario dict>", std::filesystem::current_path(),
                               options);
}

fopid::Scenario load_with_gil(const py::handle& scenario, bool templated) {
  const ScenarioInput in = scenario_input(scenario);
  py::gil_scoped_release release;
  return load(in, templated);
}

// ---------------------------------------------------------------------------------------------
// Gains

const char* const kGainNames[5] = {"kp", "ki", "kd", "lambda", "mu"};

// None: the scenario's; a dict of some of kp, ki, kd, lambda, mu (each a scalar for every joint
// or one value per joint; the others from the scenario); or 5 numbers (kp, ki, kd, λ, μ) for
// every joint.
fopid::Gains gains_from(const py::handle& obj, const fopid::Scenario& sc) {
  const int n = sc.dof();
  if (obj.is_none()) return sc.gains;
  fopid::Gains g = sc.gains;
  if (py::isinstance<py::dict>(obj)) {
    JointVector* fields[5] = {&g.kp, &g.ki, &g.kd, &g.lambda, &g.mu};
    for (const auto& item : obj.cast<py::dict>()) {
      const std::string key = py::str(item.first);
      int k = 0;
      while (k < 5 && key != kGainNames[k]) ++k;
      if (k == 5) {
        throw py::value_error("gains: unknown key '" + key + "' (expected kp, ki, kd, lambda, mu)");
      }
      const std::string name = "gains['" + key + "']";
      const py::array_t<double> a = real_array(item.second, name);
      if (a.ndim() == 0) {
        fields[k]->setConstant(n, a.data()[0]);
      } else {
        *fields[k] = to_vector(item.second, n, name);
      }
    }
  } else {
    const JointVector v = to_vector(obj, 5, "gains");
    g = fopid::Gains::uniform(n, v(0), v(1), v(2), v(3), v(4));
  }
  try {
    fopid::validate(g, n);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("gains: ") + e.what());
  }
  // The rule of a scenario's gains: and of fopid simulate --gains (kp, ki, kd >= 0 too), which
  // the library's validate leaves to user input.
  const JointVector* values[5] = {&g.kp, &g.ki, &g.kd, &g.lambda, &g.mu};
  for (int k = 0; k < 5; ++k) {
    for (int i = 0; i < n; ++i) {
      const std::string why = fopid::gain_rule_violation(kGainNames[k], (*values[k])(i));
      if (why.empty()) continue;
      std::ostringstream what;
      what << "gains: " << kGainNames[k];
      if (!values[k]->isConstant((*values[k])(0), 0.0)) what << "[" << i << "]";
      what << ": " << why << ", got " << std::setprecision(17) << (*values[k])(i);
      throw py::value_error(what.str());
    }
  }
  return g;
}

py::dict gains_dict(const fopid::Gains& g) {
  py::dict d;
  d["kp"] = to_numpy(g.kp);
  d["ki"] = to_numpy(g.ki);
  d["kd"] = to_numpy(g.kd);
  d["lambda"] = to_numpy(g.lambda);
  d["mu"] = to_numpy(g.mu);
  return d;
}

// ---------------------------------------------------------------------------------------------
// Results

py::dict feasibility_dict(const fopid::Scenario& sc, const fopid::FeasibilityReport& f) {
  py::dict d;  // the keys of summary.json's "feasibility"
  d["feasible"] = f.feasible;
  d["peak_torque_required"] = to_numpy(f.peak_torque);
  d["peak_time"] = to_numpy(f.peak_time);
  d["torque_limit"] = to_numpy(f.limit);
  d["margin"] = to_numpy(f.margin);
  d["warnings"] = f.warnings;
  d["joint_names"] = sc.model->info().joint_names;
  return d;
}

// The metrics under summary.json's keys (plus torque_excess, which it leaves out).
void add_metrics(py::dict& d, const fopid::Metrics& m) {
  d["itae"] = m.itae;
  d["iae"] = m.iae;
  d["ise"] = m.ise;
  d["itse"] = m.itse;
  d["max_abs_error"] = to_numpy(m.max_abs_error);
  d["settling_time"] = to_numpy(m.settling_time);
  d["settled"] = bool_array(m.settled);
  d["peak_torque_commanded"] = to_numpy(m.peak_torque_commanded);
  d["peak_torque_applied"] = to_numpy(m.peak_torque_applied);
  d["saturated_time"] = to_numpy(m.saturated_time);
  d["torque_excess"] = to_numpy(m.torque_excess);
  d["energy"] = m.energy;
  d["diverged"] = m.diverged;
  d["divergence_time"] = m.divergence_time;
  d["divergence_reason"] = m.divergence_reason;
  d["cost"] = m.cost;
}

py::dict simulate(const py::handle& scenario, const py::handle& gains_obj,
                  const std::optional<int>& decimation, bool templated) {
  if (decimation && *decimation < 1) throw py::value_error("decimation: must be >= 1");
  const fopid::Scenario sc = load_with_gil(scenario, templated);
  const fopid::Gains gains = gains_from(gains_obj, sc);
  fopid::SimulationResult result;
  fopid::FeasibilityReport feasibility;
  std::string summary;
  {
    py::gil_scoped_release release;
    feasibility = fopid::check_feasibility(sc);
    result = fopid::simulate(sc, gains, {.record = true, .decimation = decimation.value_or(0)});
    summary = fopid::summary_json(sc, gains, result, feasibility);
  }
  const int n = sc.dof();
  const auto rows = static_cast<py::ssize_t>(result.log.size());
  py::array_t<double> t(rows);
  const char* const names[7] = {"q",           "qd",        "q_desired", "error", "tau_commanded",
                                "tau_applied", "q_measured"};
  std::vector<py::array_t<double>> series;
  for (int k = 0; k < 7; ++k) series.emplace_back(std::vector<py::ssize_t>{rows, n});
  for (py::ssize_t r = 0; r < rows; ++r) {
    const fopid::LogRow& row = result.log[r];
    t.mutable_data()[r] = row.t;
    const JointVector* values[7] = {
        &row.q,           &row.qd,        &row.q_desired, &row.error, &row.tau_commanded,
        &row.tau_applied, &row.q_measured};
    for (int k = 0; k < 7; ++k) {
      double* out = series[k].mutable_data() + r * n;
      for (int i = 0; i < n; ++i) out[i] = (*values[k])(i);
    }
  }
  py::dict d;
  d["t"] = t;
  for (int k = 0; k < 7; ++k) d[names[k]] = series[k];
  add_metrics(d, result.metrics);
  d["torque_limit"] = to_numpy(sc.effort_limit);
  d["steps"] = result.steps;
  d["gains"] = gains_dict(gains);
  d["feasibility"] = feasibility_dict(sc, feasibility);
  d["joint_names"] = sc.model->info().joint_names;
  // The scenario as summary.json describes it (names, operators, noise, ...).
  d["scenario"] = py::module_::import("json").attr("loads")(summary)["scenario"];
  return d;
}

py::dict check(const py::handle& scenario, bool templated) {
  const fopid::Scenario sc = load_with_gil(scenario, templated);
  fopid::FeasibilityReport f;
  {
    py::gil_scoped_release release;
    f = fopid::check_feasibility(sc);
  }
  return feasibility_dict(sc, f);
}

// ---------------------------------------------------------------------------------------------
// Tuning

py::dict gains5(const std::array<double, 5>& g) {
  py::dict d;
  for (int k = 0; k < 5; ++k) d[kGainNames[k]] = g[k];
  return d;
}

// (kp, ki, kd[, λ, μ]) -> five values, λ = μ = 1 for the IOPID's three.
std::array<double, 5> full(const pagmo::vector_double& x) {
  std::array<double, 5> g{0, 0, 0, 1, 1};
  for (std::size_t k = 0; k < x.size() && k < 5; ++k) g[k] = x[k];
  return g;
}

py::dict evaluation_dict(const fopid::tuner::Evaluation& e) {
  py::dict d;  // the keys of result.json's "evaluation", then the simulator's metrics
  d["cost"] = e.cost;
  d["itae"] = e.itae;
  d["penalty"] = e.penalty;
  d["torque_excess_s"] = e.excess;
  d["diverged"] = e.diverged;
  py::dict metrics;
  add_metrics(metrics, e.metrics);
  d["saturated_time"] = metrics["saturated_time"];
  d["peak_torque_commanded"] = metrics["peak_torque_commanded"];
  d["peak_torque_applied"] = metrics["peak_torque_applied"];
  d["metrics"] = metrics;
  return d;
}

py::dict history_dict(const std::vector<fopid::tuner::HistoryPoint>& history) {
  const auto n = static_cast<py::ssize_t>(history.size());
  py::array_t<long long> iteration(n), fevals(n);
  py::array_t<double> best(n), wall(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    iteration.mutable_data()[i] = history[i].iteration;
    fevals.mutable_data()[i] = static_cast<long long>(history[i].fevals);
    best.mutable_data()[i] = history[i].best_cost;
    wall.mutable_data()[i] = history[i].wall_seconds;
  }
  py::dict d;
  d["iteration"] = iteration;
  d["fevals"] = fevals;
  d["best_cost"] = best;
  d["wall_seconds"] = wall;
  return d;
}

// A Python exception caught inside the run (KeyboardInterrupt from a signal handler, or one
// raised by the caller's progress function), raised again once the run has ended.
class PendingError {
 public:
  ~PendingError() {
    if (type_ != nullptr) {
      py::gil_scoped_acquire gil;
      Py_XDECREF(type_);
      Py_XDECREF(value_);
      Py_XDECREF(traceback_);
    }
  }
  bool set() const { return type_ != nullptr; }
  void fetch() {  // with the GIL, a Python error set
    if (type_ == nullptr) {
      PyErr_Fetch(&type_, &value_, &traceback_);
    } else {
      PyErr_Clear();  // keep the first one
    }
  }
  [[noreturn]] void raise() {  // with the GIL
    PyErr_Restore(type_, value_, traceback_);
    type_ = value_ = traceback_ = nullptr;
    throw py::error_already_set();
  }

 private:
  PyObject* type_ = nullptr;
  PyObject* value_ = nullptr;
  PyObject* traceback_ = nullptr;
};

// Runs `work` (without the GIL) on a thread of its own while this thread checks for signals
// every 20 ms: PyErr_CheckSignals acts only on the main thread, and `work` may be anywhere
// (the global stage, the refinement, the side-by-side rounds) when Ctrl-C comes. A signal's
// error is kept in `pending` and sets `stop`, which `work` must honour. Without a thread to
// spare (a resource limit), `work` runs here, stopped only where it polls itself.
void run_interruptible(const std::function<void()>& work, std::atomic<bool>& stop,
                       PendingError& pending) {
  std::exception_ptr failure;
  std::mutex mutex;
  std::condition_variable ended;
  bool done = false;
  {
    py::gil_scoped_release release;
    std::thread worker;
    try {
      worker = std::thread([&] {
        try {
          work();
        } catch (...) {
          failure = std::current_exception();
        }
        const std::lock_guard<std::mutex> lock(mutex);
        done = true;
        ended.notify_one();
      });
    } catch (const std::system_error&) {
      work();
      return;
    }
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mutex);
        if (ended.wait_for(lock, std::chrono::milliseconds(20), [&] { return done; })) break;
      }
      const py::gil_scoped_acquire gil;
      if (!pending.set() && PyErr_CheckSignals() != 0) {
        pending.fetch();
        stop.store(true);
      }
    }
    worker.join();
  }
  if (failure) std::rethrow_exception(failure);
}

// The `penalty` keyword of tune() and evaluate(): `fopid tune --penalty`'s names.
fopid::tuner::Penalty penalty_of(const std::string& name) {
  const std::optional<fopid::tuner::Penalty> p = fopid::tuner::parse_penalty(name);
  if (!p) throw py::value_error("penalty: unknown '" + name + "' (excess, time, death, none)");
  return *p;
}

// The `threads` keyword of tune() and evaluate(): 0 = all cores, as `--threads`.
void check_threads(long long threads) {
  if (threads < 0 || threads > 4096)
    throw py::value_error("threads: must be in [0, 4096] (0 = all cores)");
}

// tune(start=): a sequence of 5 numbers (kp, ki, kd, λ, μ), 3 for the IOPID; the messages of
// `fopid tune --start` with the keyword's name.
pagmo::vector_double start_vector(const py::object& start, std::size_t dimension) {
  const std::string form = dimension == 3 ? "kp,ki,kd" : "kp,ki,kd,lambda,mu";
  if (py::isinstance<py::str>(start) || !py::isinstance<py::sequence>(start)) {
    throw py::value_error("start: expected a sequence " + form + " (" + std::to_string(dimension) +
                          " numbers)");
  }
  pagmo::vector_double x;
  for (const py::handle item : start.cast<py::sequence>()) {
    double v = std::numeric_limits<double>::quiet_NaN();
    try {
      v = item.cast<double>();
    } catch (const py::cast_error&) {
    }
    if (!std::isfinite(v)) {
      throw py::value_error("start: not a finite number: '" + py::str(item).cast<std::string>() +
                            "' (expected " + form + ")");
    }
    x.push_back(v);
  }
  if (x.size() != dimension) {
    throw py::value_error("start: expected " + form + " (" + std::to_string(dimension) +
                          " numbers), got " + std::to_string(x.size()));
  }
  return x;
}

// tune(bounds=): {gain: (lo, hi)} for any of kp, ki, kd, lambda, mu; the messages of
// `fopid tune --bounds` (tuning_bound_violation) with the keyword's name.
fopid::TuningBounds bounds_of(const py::object& bounds) {
  if (!py::isinstance<py::dict>(bounds)) {
    throw py::value_error("bounds: expected a dict {gain: (lo, hi)} (kp, ki, kd, lambda, mu)");
  }
  fopid::TuningBounds b;
  for (const auto& [key, value] : bounds.cast<py::dict>()) {
    const std::string name = py::str(key).cast<std::string>();
    std::size_t k = 0;
    while (k < fopid::TuningBounds::kNames.size() && fopid::TuningBounds::kNames[k] != name) ++k;
    if (k == fopid::TuningBounds::kNames.size()) {
      throw py::value_error("bounds: unknown gain '" + name + "' (kp, ki, kd, lambda, mu)");
    }
    const std::string got = py::repr(value).cast<std::string>();
    double lo = std::numeric_limits<double>::quiet_NaN(), hi = lo;
    bool pair = false;
    if (!py::isinstance<py::str>(value) && py::isinstance<py::sequence>(value)) {
      const py::sequence seq = value.cast<py::sequence>();
      if (seq.size() == 2) {
        try {
          lo = seq[0].cast<double>();
          hi = seq[1].cast<double>();
          pair = true;
        } catch (const py::cast_error&) {
        }
      }
    }
    if (!pair) {
      throw py::value_error("bounds: " + name + ": expected (lo, hi) with two numbers, got " + got);
    }
    const std::string why = fopid::tuning_bound_violation(name, lo, hi);
    if (!why.empty()) throw py::value_error("bounds: " + name + ": " + why + ", got " + got);
    b.range[k] = std::make_pair(lo, hi);
  }
  return b;
}

py::dict tune(const py::handle& scenario, const std::string& algorithm, long long pop,
              long long iters, long long seed, long long threads, bool refine, bool iopid,
              const std::string& penalty, const py::object& progress, bool templated,
              const py::object& start, const py::object& bounds) {
  namespace t = fopid::tuner;
  t::TuneOptions options;
  const std::optional<t::Algorithm> a = t::parse_algorithm(algorithm);
  if (!a) {
    throw py::value_error("algorithm: unknown '" + algorithm + "' (gwo, sga, pso, de, cmaes)");
  }
  const fopid::tuner::Penalty p = penalty_of(penalty);
  // The ranges of `fopid tune`'s options.
  if (pop < 3 || pop > 100000) throw py::value_error("pop: must be in [3, 100000]");
  if (iters < 0 || iters > std::numeric_limits<unsigned>::max()) {
    throw py::value_error("iters: must be >= 0");
  }
  if (seed < 0 || seed > std::numeric_limits<unsigned>::max()) {
    throw py::value_error("seed: must be in [0, 2^32 - 1]");
  }
  check_threads(threads);
  if (!progress.is_none() && !PyCallable_Check(progress.ptr())) {
    throw py::value_error("progress: must be callable or None");
  }
  options.global.algorithm = *a;
  options.global.population = static_cast<unsigned>(pop);
  options.global.generations = static_cast<unsigned>(iters);
  options.global.seed = static_cast<unsigned>(seed);
  options.global.threads = static_cast<int>(threads);
  options.problem.iopid = iopid;
  options.problem.penalty = p;
  options.refine = refine;
  if (!bounds.is_none()) options.bounds = bounds_of(bounds);
  if (!start.is_none()) options.start = start_vector(start, iopid ? 3 : 5);
  std::ostringstream notes;  // a start outside the box: projected, with a note (as the CLI)
  options.notes = &notes;

  auto sc = std::make_shared<const fopid::Scenario>(load_with_gil(scenario, templated));
  std::atomic<bool> stop{false};
  PendingError pending;
  options.global.progress = [&](const t::HistoryPoint& h) {
    py::gil_scoped_acquire gil;
    if (pending.set()) return;
    if (PyErr_CheckSignals() != 0) {
      pending.fetch();
      stop.store(true);
      // The result is discarded (KeyboardInterrupt follows): skip the refinement too. Tune
      // reads `refine` after the global stage, and holds `options` by reference.
      options.refine = false;
      return;
    }
    if (!progress.is_none()) {
      try {
        progress(h.iteration, h.fevals, h.best_cost);
      } catch (py::error_already_set& e) {
        e.restore();
        pending.fetch();
        stop.store(true);
        options.refine = false;
      }
    }
  };
  options.global.stop = &stop;
  options.refinement.stop = &stop;  // Ctrl-C during the refinement too: no more simulations
  t::TuneSummary s;
  run_interruptible([&] { t::Tune(options, sc, &s); }, stop, pending);
  if (pending.set()) pending.raise();
  py::list note_list;
  {
    std::istringstream lines(notes.str());
    for (std::string line; std::getline(lines, line);) {
      if (line.empty()) continue;
      note_list.append(line);
      if (PyErr_WarnEx(PyExc_UserWarning, line.c_str(), 1) != 0) throw py::error_already_set();
    }
  }

  py::dict d;
  d["gains"] = gains5(s.best_gains);
  d["cost"] = s.best_evaluation.cost;
  d["itae"] = s.best_evaluation.itae;
  d["evaluation"] = evaluation_dict(s.best_evaluation);
  d["history"] = history_dict(s.global.history);
  d["interrupted"] = s.global.interrupted;
  py::dict global;
  global["seed"] = s.winner < s.restarts.size() ? s.restarts[s.winner].seed : options.global.seed;
  global["gains"] = gains5(full(s.global.best_x));
  global["x"] = s.global.best_x;
  global["cost"] = s.global.best_f;
  global["evaluation"] = evaluation_dict(s.global_evaluation);
  global["fevals"] = s.global.fevals;
  global["repeats"] = s.global.repeats;
  global["wall_seconds"] = s.global.wall_seconds;
  global["interrupted"] = s.global.interrupted;
  d["global"] = global;
  if (s.refined) {
    const t::RefineSummary& r = s.refinement;
    py::dict refinement;
    refinement["gains"] = gains5(full(r.x));
    refinement["x"] = r.x;
    refinement["cost_before"] = r.cost_start;
    refinement["cost_after"] = r.cost;
    refinement["itae_before"] = r.itae_start;
    refinement["itae_after"] = r.itae;
    refinement["improved"] = r.improved;
    refinement["simulations"] = r.simulations;
    refinement["wall_seconds"] = r.wall_seconds;
    refinement["report"] = r.brief_report;  // the method's stop reason, as result.json
    refinement["method"] = t::to_string(r.method);
    refinement["start"] = r.x_start;
    refinement["start_requested"] = r.x_requested;
    refinement["start_projected"] = r.start_projected;
    d["refinement"] = refinement;
  } else {
    d["refinement"] = py::none();
  }
  d["scenario"] = s.scenario_name;
  d["problem"] = s.problem_name;
  d["algorithm"] = t::to_string(options.global.algorithm);
  d["population"] = options.global.population;
  d["generations"] = options.global.generations;
  d["seed"] = options.global.seed;
  d["threads"] = t::resolve_threads(options.global.threads);
  d["iopid"] = iopid;
  d["penalty"] = t::to_string(options.problem.penalty);
  d["wall_seconds"] = s.wall_seconds;
  py::list lower, upper;
  for (std::size_t k = 0; k < s.lower.size(); ++k) {
    lower.append(s.lower[k]);
    upper.append(s.upper[k]);
  }
  d["bounds"] = py::make_tuple(lower, upper);  // the box used, in x's order
  py::list active;
  for (const auto& [k, is_upper] : t::active_bounds(s.best_x, s.lower, s.upper))
    active.append(
        py::make_tuple(std::string(fopid::TuningBounds::kNames[k]), is_upper ? "upper" : "lower"));
  d["active_bounds"] = active;
  d["start"] = options.start ? py::cast(*options.start) : py::none();
  d["notes"] = note_list;
  return d;
}

// evaluate(candidates=): decision vectors x = (kp, ki, kd, λ, μ), or (kp, ki, kd) with iopid,
// the same for every joint; each checked as gains, so that a bad one is refused by its index.
std::vector<pagmo::vector_double> candidates_of(const py::handle& obj, bool iopid, int dof) {
  const std::size_t dimension = iopid ? 3 : 5;
  const std::string form = iopid ? "(kp, ki, kd)" : "(kp, ki, kd, lambda, mu)";
  const py::array_t<double> a = real_array(obj, "candidates");
  if (a.ndim() != 2 || a.shape(1) != static_cast<py::ssize_t>(dimension)) {
    throw py::value_error("candidates: expected shape (n, " + std::to_string(dimension) +
                          "), one row " + form + " per candidate, got " + shape_text(a));
  }
  std::vector<pagmo::vector_double> xs;
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    const double* row = a.data() + i * a.shape(1);
    pagmo::vector_double x(row, row + dimension);
    try {
      fopid::tuner::check_candidate(x, iopid, dof);  // gains >= 0, orders in range, finite
    } catch (const std::invalid_argument& e) {
      throw py::value_error("candidates[" + std::to_string(i) + "]: " + e.what());
    }
    xs.push_back(std::move(x));
  }
  return xs;
}

// The tuner's objective J (eq. 22 plus the torque penalty) of many candidates: batched on SIMD
// lanes and spread over threads as a tuning run's evaluations are. Between blocks of candidates
// the GIL is taken to let Ctrl-C through (KeyboardInterrupt).
py::list evaluate(const py::handle& scenario, const py::handle& candidates, bool iopid,
                  const std::string& penalty, long long threads, long long batch, bool templated) {
  namespace t = fopid::tuner;
  const t::Penalty p = penalty_of(penalty);
  check_threads(threads);
  if (batch != 0 && batch != 1 && batch != 2 && batch != 4 && batch != 8) {
    throw py::value_error("batch: must be 0 (the widest the processor runs), 1, 2, 4 or 8");
  }
  auto sc = std::make_shared<const fopid::Scenario>(load_with_gil(scenario, templated));
  const std::vector<pagmo::vector_double> xs = candidates_of(candidates, iopid, sc->dof());
  t::ProblemOptions options;
  options.iopid = iopid;
  options.penalty = p;
  options.batch_lanes = static_cast<int>(batch);
  options.executor = std::make_shared<const t::ThreadExecutor>(static_cast<int>(threads));
  const t::TuningProblem problem(sc, options);
  // Blocks of candidates, between which Ctrl-C is looked at (a lane's result does not depend
  // on the block it is simulated in).
  constexpr std::size_t kBlock = 256;
  std::vector<t::Evaluation> evaluations;
  evaluations.reserve(xs.size());
  for (std::size_t begin = 0; begin < xs.size(); begin += kBlock) {
    const std::vector<pagmo::vector_double> block(
        xs.begin() + static_cast<std::ptrdiff_t>(begin),
        xs.begin() + static_cast<std::ptrdiff_t>(std::min(xs.size(), begin + kBlock)));
    {
      py::gil_scoped_release release;
      for (t::Evaluation& e : problem.evaluate_batch(block)) evaluations.push_back(std::move(e));
    }
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  }
  py::list out;
  for (const t::Evaluation& e : evaluations) out.append(evaluation_dict(e));
  return out;
}

}  // namespace

PYBIND11_MODULE(_fopid, m) {
  m.doc() = "Closed-form robot dynamics and FOPID computed-torque control (docs/python.md)";

  // Bad input -> ValueError carrying the CLI's message (after its "error: ").
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const fopid::ScenarioError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const rdyn::ModelError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::class_<Model>(m, "Model",
                    "Rigid-body dynamics of a serial chain of a URDF: M(q), C(q, q̇), G(q), "
                    "C q̇ + G, inverse dynamics (SI units, friction not included).")
      .def(py::init([](const py::object& urdf, const std::optional<std::string>& root,
                       const std::optional<std::string>& tip, const py::object& lock,
                       bool templated, bool allow_nonphysical_inertia) {
             return std::make_unique<Model>(path_from(urdf, "urdf"), root, tip, lock, templated,
                                            allow_nonphysical_inertia);
           }),
           py::arg("urdf"), py::arg("root") = py::none(), py::arg("tip") = py::none(),
           py::arg("lock") = py::none(), py::kw_only(), py::arg("templated") = false,
           py::arg("allow_nonphysical_inertia") = false,
           "Loads the chain root -> tip of `urdf` (defaults as urdf2dyn). `lock` = {joint name: "
           "value} fixes joints at a value (rad or m), as urdf2dyn --lock: on the chain this "
           "removes them (fewer DoF); movable joints off the chain are locked at 0 anyway. "
           "allow_nonphysical_inertia=True accepts tensors that violate the triangle "
           "inequality. Uses the compiled-in generated code when the file is one of the models "
           "built in (file stem and SHA-256) and the chain is its default one (no lock), else "
           "the generated code JIT-compiled on first use (cached), else (no compiler) the "
           "templated algorithms; templated=True forces the latter.")
      .def_property_readonly(
          "dof", [](const py::handle& p) { return live(p).dof(); }, "number of joints")
      .def_property_readonly(
          "joint_names",
          [](const py::handle& p) {
            const Model& self = live(p);
            return self.info().joint_names;
          },
          "joint names, root to tip")
      .def_property_readonly(
          "implementation",
          [](const py::handle& p) {
            const Model& self = live(p);
            return self.info().implementation;
          },
          "'generated' (closed form, compiled in or JIT-compiled) or 'templated'")
      .def_property_readonly(
          "code_source",
          [](const py::handle& p) {
            const Model& self = live(p);
            return self.info().code_source;
          },
          "'compiled-in', 'jit' (generated and compiled at run time, cached) or 'templated'")
      .def_property_readonly(
          "source",
          [](const py::handle& p) {
            const Model& self = live(p);
            return self.info().source;
          },
          "the URDF path")
      .def_property_readonly(
          "position_lower",
          [](const py::handle& p) {
            const Model& self = live(p);
            return to_numpy(self.info().position_lower);
          },
          "rad (m); -inf for continuous joints")
      .def_property_readonly(
          "position_upper",
          [](const py::handle& p) {
            const Model& self = live(p);
            return to_numpy(self.info().position_upper);
          },
          "rad (m); +inf for continuous joints")
      .def_property_readonly(
          "velocity_limit",
          [](const py::handle& p) {
            const Model& self = live(p);
            return to_numpy(self.info().velocity_limit);
          },
          "rad/s (m/s); 0 = not given")
      .def_property_readonly(
          "effort_limit",
          [](const py::handle& p) {
            const Model& self = live(p);
            return to_numpy(self.info().effort_limit);
          },
          "N·m (N); 0 = not given")
      .def_property_readonly(
          "damping",
          [](const py::handle& p) {
            const Model& self = live(p);
            return to_numpy(self.info().damping);
          },
          "viscous friction, N·m·s/rad")
      .def_property_readonly(
          "coulomb",
          [](const py::handle& p) {
            const Model& self = live(p);
            return to_numpy(self.info().coulomb);
          },
          "Coulomb friction, N·m")
      .def(
          "mass_matrix",
          [](const py::handle& p, const py::handle& q) { return live(p).mass_matrix(q); },
          py::arg("q"), "M(q), (dof, dof), kg·m²")
      .def(
          "bias",
          [](const py::handle& p, const py::handle& q, const py::handle& qd) {
            return live(p).bias(q, qd);
          },
          py::arg("q"), py::arg("qd"), "C(q, q̇) q̇ + G(q), (dof,), N·m")
      .def(
          "gravity", [](const py::handle& p, const py::handle& q) { return live(p).gravity(q); },
          py::arg("q"), "G(q), (dof,), N·m")
      .def(
          "coriolis_matrix",
          [](const py::handle& p, const py::handle& q, const py::handle& qd) {
            return live(p).coriolis_matrix(q, qd);
          },
          py::arg("q"), py::arg("qd"),
          "C(q, q̇), (dof, dof), N·m·s/rad (Christoffel symbols: Ṁ − 2C skew-symmetric)")
      .def(
          "inverse_dynamics",
          [](const py::handle& p, const py::handle& q, const py::handle& qd,
             const py::handle& qdd) { return live(p).inverse_dynamics(q, qd, qdd); },
          py::arg("q"), py::arg("qd"), py::arg("qdd"),
          "τ = M q̈ + C q̇ + G, (dof,), N·m (no friction)")
      .def(
          "friction",
          [](const py::handle& p, const py::handle& qd, double velocity_scale) {
            return live(p).friction(qd, velocity_scale);
          },
          py::arg("qd"), py::arg("velocity_scale") = 0.0,
          "F(q̇) = damping q̇ + coulomb sign(q̇), N·m; velocity_scale > 0 (rad/s) smooths "
          "sign to tanh(q̇ / velocity_scale)")
      .def("__repr__", [](const py::handle& p) {
        const Model& self = live(p);

        return "fopid.Model('" + self.info().source + "', dof=" + std::to_string(self.dof()) +
               ", implementation='" + self.info().implementation + "')";
      });

  m.def("simulate", &simulate, py::arg("scenario"), py::arg("gains") = py::none(), py::kw_only(),
        py::arg("decimation") = py::none(), py::arg("templated") = false,
        "Closed-loop run of a scenario (YAML path or dict). gains: None (the scenario's), a "
        "dict of kp/ki/kd/lambda/mu (scalars or per joint; missing ones from the scenario) or "
        "5 numbers. Returns the logged time series (t, q, qd, q_desired, error, tau_commanded, "
        "tau_applied, q_measured; (samples, dof)) and the metrics under summary.json's keys. "
        "templated=True uses the templated dynamics even for a compiled-in model (--templated).");
  m.def("check", &check, py::arg("scenario"), py::kw_only(), py::arg("templated") = false,
        "Feasibility of the scenario's reference under the torque limits (fopid check).");
  m.def("tune", &tune, py::arg("scenario"), py::arg("algorithm") = "gwo", py::arg("pop") = 30,
        py::arg("iters") = 100, py::arg("seed") = 1, py::arg("threads") = 0,
        py::arg("refine") = true, py::arg("iopid") = false, py::kw_only(),
        py::arg("penalty") = "excess", py::arg("progress") = py::none(),
        py::arg("templated") = false, py::arg("start") = py::none(), py::arg("bounds") = py::none(),
        "Global search (GWO or a pagmo baseline) then a refinement (BOBYQA by default) of the "
        "FOPID gains "
        "(fopid tune). progress(iteration, fevals, best_cost) is called after every iteration. "
        "Ctrl-C stops at the next iteration boundary (in the refinement: before the next "
        "simulation) and raises KeyboardInterrupt. "
        "start: (kp, ki, kd, lambda, mu), or (kp, ki, kd) with iopid=True, where the refinement "
        "starts (--start; projected into the box with a UserWarning; iters=0 skips the global "
        "stage). bounds: {gain: (lo, hi)} for any of kp, ki, kd, lambda, mu, over the "
        "scenario's tuning.bounds (--bounds).");
  m.def("evaluate", &evaluate, py::arg("scenario"), py::arg("candidates"), py::kw_only(),
        py::arg("iopid") = false, py::arg("penalty") = "excess", py::arg("threads") = 0,
        py::arg("batch") = 0, py::arg("templated") = false,
        "The tuner's objective J = ITAE + penalty (tune()'s 'evaluation') of many candidates at "
        "once, for an optimiser or a sweep of your own: candidates is (n, 5), one row kp, ki, "
        "kd, lambda, mu per candidate (the same on every joint), or (n, 3) with iopid=True. "
        "Simulated on SIMD lanes (batch: 0 the widest the processor runs, 1 one at a time, 2, 4, "
        "8; the same costs as one at a time) and on `threads` threads (0 = all cores; the result "
        "does not depend on it). Returns one dict per candidate, in "
        "order, with the keys of tune()'s 'evaluation'. Ctrl-C stops between blocks of 256 "
        "candidates (KeyboardInterrupt).");
  m.attr("compiled_models") = [] {
    std::vector<std::string> stems;
    for (const fopid::CompiledModel& model : fopid::compiled_models()) {
      stems.emplace_back(model.stem);
    }
    return stems;
  }();
}
