// The `fopid` subcommands (see fopid/cli.hpp).
#include "fopid/cli.hpp"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "fopid/json.hpp"
#include "rdyn/io.hpp"
#include "rdyn/urdf_chain.hpp"

namespace fopid {

namespace {

using json::array;
using json::quoted;
using JsonObject = json::Object;

std::string format_number(double v, int digits = 12) {
  return json::number(v, digits);
}

std::string_view definition_name(Definition d) {
  return d == Definition::kCaputo ? "caputo" : "riemann-liouville";
}

std::string gains_json(const Gains& g, int indent) {
  return JsonObject(indent)
      .raw("kp", array(g.kp))
      .raw("ki", array(g.ki))
      .raw("kd", array(g.kd))
      .raw("lambda", array(g.lambda))
      .raw("mu", array(g.mu))
      .text();
}

std::string feasibility_json(const FeasibilityReport& f, int indent) {
  return JsonObject(indent)
      .boolean("feasible", f.feasible)
      .raw("peak_torque_required", array(f.peak_torque))
      .raw("peak_time", array(f.peak_time))
      .raw("torque_limit", array(f.limit))
      .raw("margin", array(f.margin))
      .raw("warnings", array(f.warnings))
      .text();
}

std::string scenario_json(const Scenario& sc, int indent) {
  std::string disturbances = "[";
  for (std::size_t i = 0; i < sc.disturbances.size(); ++i) {
    const TorqueDisturbance& d = sc.disturbances[i];
    disturbances += (i ? ", " : "");
    disturbances += JsonObject(indent + 4)
                        .str("type", d.shape == DisturbanceShape::kPulse ? "pulse" : "step")
                        .num("start", d.start)
                        .num("width", d.shape == DisturbanceShape::kPulse ? d.width : 0.0)
                        .raw("torque", array(d.torque))
                        .text();
  }
  disturbances += "]";
  std::string noise = "[";
  for (std::size_t i = 0; i < sc.noise.size(); ++i) {
    const SensorNoise& s = sc.noise[i];
    JointVector joints(static_cast<int>(s.joints.size()));
    for (std::size_t k = 0; k < s.joints.size(); ++k) joints(k) = s.joints[k] + 1;
    noise += (i ? ", " : "");
    noise += JsonObject(indent + 4)
                 .raw("joints", array(joints))
                 .raw("std", array(s.std_dev))
                 .num("start", s.start)
                 .num("end", s.end)
                 .num("cutoff_hz", s.cutoff_hz)
                 .text();
  }
  noise += "]";
  JointVector scale = JointVector::Ones(sc.dof());
  for (std::size_t i = 0; i < sc.mismatch.link_mass_scale.size(); ++i) {
    scale(i) = sc.mismatch.link_mass_scale[i];
  }
  const JointVector com = sc.mismatch.payload_com;
  return JsonObject(indent)
      .str("name", sc.name)
      .str("model", sc.model_path.filename().string())
      .str("model_dynamics", sc.model->info().implementation)
      .str("plant_dynamics", sc.plant->info().implementation)
      .raw("joint_names", array(sc.model->info().joint_names))
      .raw("q_start", array(sc.reference.start()))
      .raw("q_end", array(sc.reference.end()))
      .num("trajectory_duration", sc.reference.duration())
      .raw("initial_offset", array(sc.initial_offset))
      .raw("initial_velocity", array(sc.initial_velocity))
      .raw("armature", array(sc.armature))
      .num("horizon", sc.horizon)
      .num("control_period", sc.control_period)
      .num("integration_step", sc.integration_step)
      .str("operator_method", std::string(to_string(sc.operators.method)))
      .str("operator_definition", std::string(definition_name(sc.operators.definition)))
      .str("derivative_input",
           sc.operators.derivative_input == DerivativeInput::kVelocity ? "velocity" : "signal")
      .num("operator_epsilon", sc.operators.epsilon)
      .num("operator_horizon", sc.operators.horizon)
      .boolean("plant_friction", sc.friction.plant)
      .boolean("friction_compensation", sc.friction.compensate)
      .num("friction_velocity_scale", sc.friction.velocity_scale)
      .raw("disturbances", disturbances)
      .raw("noise", noise)
      .raw("seed", std::to_string(sc.seed))
      .num("payload_mass", sc.mismatch.payload_mass)
      .raw("payload_com", array(com))
      .raw("link_mass_scale", array(scale))
      .num("divergence_bound", sc.divergence.error_bound)
      .num("divergence_penalty", sc.divergence.penalty)
      .text();
}

void print_summary(std::ostream& out, const SimulationResult& r) {
  const Metrics& m = r.metrics;
  out << "ITAE " << format_number(m.itae, 6) << "  IAE " << format_number(m.iae, 6) << "  ISE "
      << format_number(m.ise, 6) << "  energy " << format_number(m.energy, 6) << " J\n";
  out << "max |e| [rad]       " << array(m.max_abs_error) << "\n";
  out << "settling time [s]   " << array(m.settling_time) << "\n";
  out << "peak applied [N·m]  " << array(m.peak_torque_applied) << "\n";
  out << "saturated time [s]  " << array(m.saturated_time) << "\n";
  if (m.diverged) {
    out << "DIVERGED at t = " << m.divergence_time << " s (" << m.divergence_reason
        << "); cost = " << format_number(m.cost) << "\n";
  }
}

Scenario load_for_command(const std::filesystem::path& path, bool templated, std::ostream& err) {
  LoadOptions options;
  options.dynamics.allow_generated = !templated;
  options.dynamics.notes = &err;
  return load_scenario(path, options);
}

}  // namespace

Gains parse_gains(const std::string& text, int dof) {
  std::vector<double> values;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(v)) {
      throw std::invalid_argument("--gains: not a number: '" + item + "'");
    }
    values.push_back(v);
  }
  if (values.size() != 5) {
    throw std::invalid_argument("--gains: expected kp,ki,kd,lambda,mu (5 numbers)");
  }
  Gains g = Gains::uniform(dof, values[0], values[1], values[2], values[3], values[4]);
  validate(g, dof);
  return g;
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
    s += format_number(row.t, 10);
    for (const JointVector* v :
         {&row.q, &row.qd, &row.q_desired, &row.error, &row.tau_commanded, &row.tau_applied}) {
      for (int i = 0; i < dof; ++i) {
        s += ',';
        s += format_number((*v)(i), 10);
      }
    }
    s += "\n";
  }
  return s;
}

std::string summary_json(const Scenario& sc, const Gains& gains, const SimulationResult& r,
                         const FeasibilityReport& feasibility) {
  const Metrics& m = r.metrics;
  return JsonObject()
             .num("itae", m.itae)
             .num("iae", m.iae)
             .num("ise", m.ise)
             .num("itse", m.itse)
             .raw("max_abs_error", array(m.max_abs_error))
             .raw("settling_time", array(m.settling_time))
             .raw("settled", array(m.settled))
             .raw("peak_torque_commanded", array(m.peak_torque_commanded))
             .raw("peak_torque_applied", array(m.peak_torque_applied))
             .raw("torque_limit", array(sc.effort_limit))
             .raw("saturated_time", array(m.saturated_time))
             .num("energy", m.energy)
             .boolean("diverged", m.diverged)
             .num("divergence_time", m.divergence_time)
             .str("divergence_reason", m.divergence_reason)
             .num("cost", m.cost)
             .raw("steps", std::to_string(r.steps))
             .raw("gains", gains_json(gains, 2))
             .raw("feasibility", feasibility_json(feasibility, 2))
             .raw("scenario", scenario_json(sc, 2))
             .text() +
         "\n";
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

int run_check(const CheckCommand& command, std::ostream& out, std::ostream& err) {
  try {
    const Scenario sc = load_for_command(command.scenario, command.templated, err);
    out << feasibility_table(sc, check_feasibility(sc));
    return kExitOk;
  } catch (const ScenarioError& e) {
    err << "error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return kExitFailure;
  }
}

int run_simulate(const SimulateCommand& command, std::ostream& out, std::ostream& err) {
  Scenario sc;
  Gains gains;
  try {
    sc = load_for_command(command.scenario, command.templated, err);
    gains = command.gains ? parse_gains(*command.gains, sc.dof()) : sc.gains;
  } catch (const ScenarioError& e) {
    err << "error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::invalid_argument& e) {
    err << "error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return kExitFailure;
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
  } catch (const std::invalid_argument& e) {
    err << "error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return kExitFailure;
  }
}

int run_cli(int argc, char** argv, std::ostream& out, std::ostream& err) {
  CLI::App app{"fopid: fractional-order PID computed-torque control of a robot arm"};
  app.require_subcommand(1);
  app.footer("Also: fopid tune SCENARIO.yaml ... (gain tuning; see fopid tune --help)");
  SimulateCommand simulate_command;
  std::string gains_text;
  bool every_step = false;
  CLI::App* sim = app.add_subcommand("simulate", "closed-loop run -> trajectory.csv, summary.json");
  sim->add_option("scenario", simulate_command.scenario, "scenario YAML")->required();
  sim->add_option("--gains", gains_text, "kp,ki,kd,lambda,mu for every joint (overrides gains)");
  sim->add_option("--out", simulate_command.out_dir, "output folder (default: out)");
  sim->add_option("--decimate", simulate_command.decimation,
                  "keep every N-th control sample (default: output.decimation, 10)")
      ->check(CLI::PositiveNumber);
  sim->add_flag("--every-step", every_step, "keep every control sample");
  sim->add_flag("--templated", simulate_command.templated,
                "use the templated algorithms even if the model is compiled in");
  CheckCommand check_command;
  CLI::App* check = app.add_subcommand("check", "torque the reference needs vs the limits");
  check->add_option("scenario", check_command.scenario, "scenario YAML")->required();
  check->add_flag("--templated", check_command.templated,
                  "use the templated algorithms even if the model is compiled in");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e, out, err);
    return code == 0 ? kExitOk : kExitUsage;
  }
  if (*sim) {
    if (!gains_text.empty()) simulate_command.gains = gains_text;
    if (every_step) simulate_command.decimation = 1;
    return run_simulate(simulate_command, out, err);
  }
  return run_check(check_command, out, err);
}

}  // namespace fopid
