// The `fopid` subcommands (see fopid/cli.hpp).
#include "fopid/cli.hpp"

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iomanip>
#include <memory>
#include <new>
#include <ostream>
#include <sstream>
#include <vector>

#include "fopid/json.hpp"
#include "rdyn/io.hpp"
#include "rdyn/urdf_chain.hpp"

namespace fopid {

namespace {

using json::Json;

// Numbers for people (the terminal summary), not for reading back.
std::string sig(double v, int digits) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}

std::string list(const JointVector& v) {
  std::string s = "[";
  for (int i = 0; i < v.size(); ++i) s += (i ? ", " : "") + sig(v(i), 12);
  return s + "]";
}

std::string_view definition_name(Definition d) {
  return d == Definition::kCaputo ? "caputo" : "riemann-liouville";
}

Json gains_json(const Gains& g) {
  Json j;
  j["kp"] = json::array(g.kp);
  j["ki"] = json::array(g.ki);
  j["kd"] = json::array(g.kd);
  j["lambda"] = json::array(g.lambda);
  j["mu"] = json::array(g.mu);
  return j;
}

Json feasibility_json(const FeasibilityReport& f) {
  Json j;
  j["feasible"] = f.feasible;
  j["peak_torque_required"] = json::array(f.peak_torque);
  j["peak_time"] = json::array(f.peak_time);
  j["torque_limit"] = json::array(f.limit);
  j["margin"] = json::array(f.margin);
  j["warnings"] = f.warnings;
  return j;
}

Json scenario_json(const Scenario& sc) {
  Json disturbances = Json::array();
  for (const TorqueDisturbance& d : sc.disturbances) {
    Json o;
    o["type"] = d.shape == DisturbanceShape::kPulse ? "pulse" : "step";
    o["start"] = d.start;
    o["width"] = d.shape == DisturbanceShape::kPulse ? d.width : 0.0;
    o["torque"] = json::array(d.torque);
    disturbances.push_back(std::move(o));
  }
  Json noise = Json::array();
  for (const SensorNoise& s : sc.noise) {
    Json joints = Json::array();
    for (const int k : s.joints) joints.push_back(k + 1);  // 1-based, as in the YAML
    Json o;
    o["joints"] = std::move(joints);
    o["std"] = json::array(s.std_dev);
    o["start"] = s.start;
    o["end"] = s.end;
    o["cutoff_hz"] = s.cutoff_hz;
    const bool differentiated = s.velocity == VelocityMeasurement::kDifferentiated;
    o["velocity"] = differentiated ? "differentiated" : "clean";
    o["velocity_cutoff_hz"] = differentiated ? velocity_cutoff(s, sc.control_period) : 0.0;
    noise.push_back(std::move(o));
  }
  JointVector scale = JointVector::Ones(sc.dof());
  for (std::size_t i = 0; i < sc.mismatch.link_mass_scale.size(); ++i) {
    scale(i) = sc.mismatch.link_mass_scale[i];
  }
  Json j;
  j["name"] = sc.name;
  j["model"] = sc.model_path.filename().string();
  j["model_dynamics"] = sc.model->info().implementation;
  j["plant_dynamics"] = sc.plant->info().implementation;
  j["dynamics"] = json::dynamics_record(*sc.model);
  j["joint_names"] = sc.model->info().joint_names;
  j["q_start"] = json::array(sc.reference.start());
  j["q_end"] = json::array(sc.reference.end());
  j["trajectory_duration"] = sc.reference.duration();
  j["initial_offset"] = json::array(sc.initial_offset);
  j["initial_velocity"] = json::array(sc.initial_velocity);
  j["armature"] = json::array(sc.armature);
  j["horizon"] = sc.horizon;
  j["control_period"] = sc.control_period;
  j["integration_step"] = sc.integration_step;
  j["operator_method"] = std::string(to_string(sc.operators.method));
  j["operator_definition"] = std::string(definition_name(sc.operators.definition));
  j["derivative_input"] =
      sc.operators.derivative_input == DerivativeInput::kVelocity ? "velocity" : "signal";
  j["operator_epsilon"] = sc.operators.epsilon;
  j["operator_horizon"] = sc.operators.horizon;
  j["plant_friction"] = sc.friction.plant;
  j["friction_compensation"] = sc.friction.compensate;
  j["friction_velocity_scale"] = sc.friction.velocity_scale;
  j["disturbances"] = std::move(disturbances);
  j["noise"] = std::move(noise);
  j["anti_windup"] = {{"method", std::string(to_string(sc.anti_windup.method))},
                      {"tracking_time", sc.anti_windup.tracking_time}};
  j["seed"] = sc.seed;
  j["payload_mass"] = sc.mismatch.payload_mass;
  j["payload_com"] = json::array(sc.mismatch.payload_com);
  j["link_mass_scale"] = json::array(scale);
  j["divergence_bound"] = sc.divergence.error_bound;
  j["divergence_penalty"] = sc.divergence.penalty;
  return j;
}

void print_summary(std::ostream& out, const SimulationResult& r) {
  const Metrics& m = r.metrics;
  out << "ITAE " << sig(m.itae, 6) << "  IAE " << sig(m.iae, 6) << "  ISE " << sig(m.ise, 6)
      << "  energy " << sig(m.energy, 6) << " J\n";
  out << "max |e| [rad]       " << list(m.max_abs_error) << "\n";
  out << "settling time [s]   " << list(m.settling_time) << "\n";
  out << "peak applied [N·m]  " << list(m.peak_torque_applied) << "\n";
  out << "saturated time [s]  " << list(m.saturated_time) << "\n";
  if (m.diverged) {
    out << "DIVERGED at t = " << m.divergence_time << " s (" << m.divergence_reason
        << "); cost = " << sig(m.cost, 12) << "\n";
  }
}

Scenario load_for_command(const std::filesystem::path& path, bool templated, JitMode jit,
                          std::ostream& err) {
  LoadOptions options;
  options.dynamics.allow_generated = !templated;
  options.dynamics.jit = jit;
  options.dynamics.notes = &err;
  return load_scenario(path, options);
}

}  // namespace

Gains parse_gains(const std::string& text, int dof) {
  static constexpr const char* kNames[] = {"kp", "ki", "kd", "lambda", "mu"};
  std::vector<double> values;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    // Decimal numbers as the candidates CSV reads them (std::from_chars: no hex, no +, no spaces).
    double v = 0.0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || ec != std::errc() || end != item.data() + item.size() ||
        !std::isfinite(v)) {
      throw std::invalid_argument("--gains: not a number: '" + item + "'");
    }
    values.push_back(v);
  }
  if (!text.empty() && text.back() == ',') {
    throw std::invalid_argument("--gains: a trailing ',' (expected kp,ki,kd,lambda,mu)");
  }
  if (values.size() != 5) {
    throw std::invalid_argument("--gains: expected kp,ki,kd,lambda,mu (5 numbers)");
  }
  for (std::size_t k = 0; k < 5; ++k) {
    const std::string why = gain_rule_violation(kNames[k], values[k]);
    if (!why.empty()) {
      throw std::invalid_argument("--gains: " + std::string(kNames[k]) + ": " + why + ", got " +
                                  sig(values[k], 12));
    }
  }
  return Gains::uniform(dof, values[0], values[1], values[2], values[3], values[4]);
}

std::string trajectory_csv(const SimulationResult& result, int dof) {
  std::string s = "t";
  for (const char* group : {"q", "qd", "q_des", "e", "tau_cmd", "tau_app"}) {
    for (int i = 1; i <= dof; ++i) {
      s += ',';
      s += group;
      s += std::to_string(i);
    }
  }
  s += "\n";
  for (const LogRow& row : result.log) {
    s += json::shortest(row.t);
    for (const JointVector* v :
         {&row.q, &row.qd, &row.q_desired, &row.error, &row.tau_commanded, &row.tau_applied}) {
      for (int i = 0; i < dof; ++i) {
        s += ',';
        s += json::shortest((*v)(i));
      }
    }
    s += "\n";
  }
  return s;
}

std::string summary_json(const Scenario& sc, const Gains& gains, const SimulationResult& r,
                         const FeasibilityReport& feasibility) {
  const Metrics& m = r.metrics;
  Json j;
  j["itae"] = m.itae;
  j["iae"] = m.iae;
  j["ise"] = m.ise;
  j["itse"] = m.itse;
  j["max_abs_error"] = json::array(m.max_abs_error);
  j["settling_time"] = json::array(m.settling_time);
  j["settled"] = m.settled;
  j["peak_torque_commanded"] = json::array(m.peak_torque_commanded);
  j["peak_torque_applied"] = json::array(m.peak_torque_applied);
  j["torque_limit"] = json::array(sc.effort_limit);
  j["saturated_time"] = json::array(m.saturated_time);
  j["energy"] = m.energy;
  j["diverged"] = m.diverged;
  j["divergence_time"] = m.divergence_time;
  j["divergence_reason"] = m.divergence_reason;
  j["cost"] = m.cost;
  j["steps"] = r.steps;
  j["gains"] = gains_json(gains);
  j["feasibility"] = feasibility_json(feasibility);
  j["scenario"] = scenario_json(sc);
  return json::dump(j);
}

std::string feasibility_table(const Scenario& sc, const FeasibilityReport& f) {
  std::ostringstream s;
  s << "Torque needed to follow the reference exactly (M q̈_d + C q̇_d + G + F, plant model "
    << sc.plant->info().implementation << "):\n";
  s << std::left << std::setw(7) << "joint" << std::setw(10) << "name" << std::right
    << std::setw(14) << "peak [N·m]" << std::setw(10) << "at [s]" << std::setw(14) << "limit [N·m]"
    << std::setw(14) << "margin [N·m]"
    << "\n";
  for (int i = 0; i < sc.dof(); ++i) {
    s << std::left << std::setw(7) << i + 1 << std::setw(10) << sc.model->info().joint_names[i]
      << std::right << std::fixed << std::setprecision(1) << std::setw(12) << f.peak_torque(i)
      << std::setprecision(3) << std::setw(10) << f.peak_time(i) << std::setprecision(1)
      << std::setw(12) << f.limit(i) << std::setw(12) << f.margin(i)
      << (f.margin(i) < 0.0 ? "  INFEASIBLE" : "") << "\n";
  }
  s << (f.feasible ? "feasible: yes\n" : "feasible: NO\n");
  for (const std::string& w : f.warnings) s << "warning: " << w << "\n";
  return s.str();
}

int report_exception(std::ostream& err) {
  try {
    throw;
  } catch (const ScenarioError& e) {
    err << "error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const rdyn::ModelError& e) {
    err << "error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::invalid_argument& e) {
    err << "error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::bad_alloc&) {
    err << "error: out of memory (std::bad_alloc)\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return kExitFailure;
  } catch (...) {
    err << "error: unknown failure\n";
    return kExitFailure;
  }
}

int run_check(const CheckCommand& command, std::ostream& out, std::ostream& err) {
  try {
    const Scenario sc = load_for_command(command.scenario, command.templated, command.jit, err);
    const FeasibilityReport feasibility = check_feasibility(sc);
    out << feasibility_table(sc, feasibility);
    return feasibility.feasible ? kExitOk : kExitInfeasible;
  } catch (...) {
    return report_exception(err);
  }
}

int run_simulate(const SimulateCommand& command, std::ostream& out, std::ostream& err) {
  Scenario sc;
  Gains gains;
  try {
    rdyn::check_output_folder(command.out_dir, "--out");
    sc = load_for_command(command.scenario, command.templated, command.jit, err);
    gains = command.gains ? parse_gains(*command.gains, sc.dof()) : sc.gains;
  } catch (...) {
    return report_exception(err);
  }
  try {
    const FeasibilityReport feasibility = check_feasibility(sc);
    if (!feasibility.feasible) {
      for (const std::string& w : feasibility.warnings) err << "warning: " << w << "\n";
      err << "warning: the torque limits will saturate the controller; tracking error is "
             "expected where the reference is infeasible (see `fopid check`).\n";
    }
    const SimulationResult result =
        simulate(sc, gains, {.record = true, .decimation = command.decimation});
    std::filesystem::create_directories(command.out_dir);
    // Written as a pair: a failure leaves neither file changed, never a new trajectory beside
    // an old summary.
    rdyn::write_files_atomically(
        {{command.out_dir / "trajectory.csv", trajectory_csv(result, sc.dof())},
         {command.out_dir / "summary.json", summary_json(sc, gains, result, feasibility)}});
    print_summary(out, result);
    out << "wrote " << (command.out_dir / "trajectory.csv").string() << " and "
        << (command.out_dir / "summary.json").string() << "\n";
    return kExitOk;
  } catch (...) {
    // The inputs are loaded and checked by now: only a std::invalid_argument from the
    // simulator (gains it refuses) is still the user's; a failed write is 1.
    return report_exception(err);
  }
}

std::string dynamics_record_line(const RobotDynamics& dynamics) {
  const DynamicsInfo& info = dynamics.info();
  std::string line = "Dynamics: " + info.code_source;
  if (!info.header_sha256.empty()) line += " (generated header SHA-256 " + info.header_sha256 + ")";
  return line;
}

void add_jit_options(CLI::App& command, JitMode& mode) {
  CLI::Option* jit = command.add_option_function<std::string>(
      "--jit",
      [&mode](const std::string& value) {
        if (const std::optional<JitMode> m = parse_jit_mode(value)) mode = *m;
      },
      "auto (default): a model not compiled in is compiled at run time into the cache "
      "(FOPID_CACHE_DIR), falling back to the templated algorithms with a warning; off; "
      "force: fail (exit 1) if it cannot be compiled");
  jit->check(CLI::IsMember({"auto", "off", "force"}));
  // Both given (--jit force --no-jit) said two things; the last one won, silently.
  command
      .add_flag_callback(
          "--no-jit", [&mode] { mode = JitMode::off; }, "same as --jit off")
      ->excludes(jit);
}

void add_simulate_commands(CLI::App& app, CommandContext& context) {
  struct Options {
    SimulateCommand simulate;
    std::string gains;
    bool every_step = false;
    CheckCommand check;
  };
  const auto o = std::make_shared<Options>();
  CLI::App* sim = app.add_subcommand("simulate", "closed-loop run -> trajectory.csv, summary.json");
  sim->add_option("scenario", o->simulate.scenario, "scenario YAML")->required();
  sim->add_option("--gains", o->gains, "kp,ki,kd,lambda,mu for every joint (overrides gains)");
  sim->add_option("--out", o->simulate.out_dir, "output folder (default: out)");
  sim->add_option("--decimate", o->simulate.decimation,
                  "keep every N-th control sample (default: output.decimation, 10)")
      ->check(CLI::Validator(
          [](const std::string& text) -> std::string {
            // Instead of CLI::PositiveNumber, whose message prints the largest double in full.
            long long v = 0;
            const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
            return ec == std::errc() && end == text.data() + text.size() && v >= 1
                       ? ""
                       : "must be a whole number >= 1, got " + text;
          },
          "N >= 1"));
  sim->add_flag("--every-step", o->every_step, "keep every control sample");
  sim->add_flag("--templated", o->simulate.templated,
                "use the templated algorithms even if the model is compiled in");
  add_jit_options(*sim, o->simulate.jit);
  sim->callback([o, &context] {
    SimulateCommand command = o->simulate;
    if (!o->gains.empty()) command.gains = o->gains;
    if (o->every_step) command.decimation = 1;
    context.code = run_simulate(command, *context.out, *context.err);
  });
  CLI::App* check = app.add_subcommand(
      "check", "torque the reference needs vs the limits (exit 3 when infeasible)");
  check->add_option("scenario", o->check.scenario, "scenario YAML")->required();
  check->add_flag("--templated", o->check.templated,
                  "use the templated algorithms even if the model is compiled in");
  add_jit_options(*check, o->check.jit);
  check->callback(
      [o, &context] { context.code = run_check(o->check, *context.out, *context.err); });
}

int run_app(CLI::App& app, CommandContext& context, int argc, const char* const* argv) {
  context.command_line = "fopid";
  for (int i = 1; i < argc; ++i) context.command_line += std::string(" ") + argv[i];
  context.code = kExitOk;
  // A file-size limit (ulimit -f) would otherwise kill the process with SIGXFSZ in the middle
  // of a write, leaving a temporary behind; ignored, write() fails with EFBIG and the write
  // reports the file and removes its temporary (rdyn::write_files_atomically).
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e, *context.out, *context.err);
    return code == 0 ? kExitOk : kExitUsage;
  }
  return context.code;
}

const CLI::Validator& thread_count_check() {
  // Instead of CLI::NonNegativeNumber, whose message prints the largest double in full.
  static const CLI::Validator check(
      [](const std::string& text) -> std::string {
        long long v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        const bool negative = ec == std::errc() ? v < 0 : !text.empty() && text[0] == '-';
        return negative ? "must be 0 (all cores) or a positive count" : "";
      },
      "0 = all cores, or N >= 1");
  return check;
}

int run_subcommand(void (*add)(CLI::App& app, CommandContext& context), int argc, char** argv,
                   std::ostream& out, std::ostream& err) {
  CLI::App app{"fopid"};
  app.name("fopid");
  app.require_subcommand(1);
  CommandContext context{.out = &out, .err = &err};
  add(app, context);
  std::vector<const char*> args{"fopid"};
  args.insert(args.end(), argv, argv + argc);  // argv[0] is the subcommand
  return run_app(app, context, static_cast<int>(args.size()), args.data());
}

int run_cli(int argc, char** argv, std::ostream& out, std::ostream& err) {
  CLI::App app{"fopid: fractional-order PID computed-torque control of a robot arm"};
  app.require_subcommand(1);
  CommandContext context{.out = &out, .err = &err};
  add_simulate_commands(app, context);
  return run_app(app, context, argc, argv);
}

}  // namespace fopid
