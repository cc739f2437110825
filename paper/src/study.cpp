// The stages of `fopid paper` (fopid/paper/paper.hpp), top to bottom: variants, feasibility,
// tuning, the recorded closed-loop runs and what they show, the optimiser comparison, the
// robustness runs. Nothing here writes files (report.cpp does).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <system_error>

#include <yaml-cpp/yaml.h>

#include "fopid/progress.hpp"
#include "fopid/tuner/parallel.hpp"
#include "study.hpp"

namespace fopid::paper {

Budget quick_budget() {
  Budget b;
  b.population = 6;
  b.generations = 3;
  b.refine_evaluations = 20;
  b.compare_population = 6;
  b.compare_generations = 2;
  b.compare_seeds = 2;
  return b;
}

namespace {

// %.{digits}g: numbers in progress lines and descriptions, for people.
std::string sig(double v, int digits) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}

// CPU time of the calling thread, s.
double thread_cpu_seconds() {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void say(const Study& s, const std::string& line) {
  if (s.options.progress) s.options.progress(line);
}

bool stopped(const Study& s) {
  return s.options.stop != nullptr && s.options.stop->load();
}

// A variant of the base YAML: `edit` changes the tree, the result is parsed (and so
// validated) exactly like a scenario file. The model is pinned to the base's resolved file so
// the written copy runs from anywhere.
Variant make_variant(const Variant& base, const YAML::Node& base_yaml, const std::string& key,
                     const std::string& description, const std::function<void(YAML::Node&)>& edit) {
  YAML::Node node = YAML::Clone(base_yaml);
  edit(node);
  node["name"] = base.scenario.name + "-" + key;
  std::error_code ec;  // absolute() throws only if the working directory is gone: keep relative
  const std::filesystem::path model = std::filesystem::absolute(base.scenario.model_path, ec);
  node["model"] = (ec ? base.scenario.model_path : model).lexically_normal().string();
  YAML::Emitter emitter;
  emitter.SetDoublePrecision(17);
  emitter << node;
  Variant v;
  v.key = key;
  v.description = description;
  v.yaml = "# " + description + "\n# Derived by `fopid paper` from " +
           base.scenario.source.filename().string() + ".\n" + emitter.c_str() + "\n";
  v.scenario = parse_scenario(v.yaml, key + ".yaml", base.scenario.source.parent_path());
  return v;
}

// The scenario file as given: its text (what the variants are derived from) and the scenario
// parsed from that same text, so the two cannot differ even if the file changes meanwhile.
Variant read_base(const std::filesystem::path& path) {
  Variant base;
  base.key = "base";
  base.description = "the scenario as given";
  LoadOptions options;
  options.dynamics.notes = &std::cerr;  // the JIT's one line, or its fallback warning
  base.scenario = load_scenario(path, options, &base.yaml);
  return base;
}

// The three closed-loop variants of a task (its YAML `yaml`, parsed as `task`).
void make_case_variants(Track& t, const Variant& task, const YAML::Node& yaml) {
  auto drop = [](std::initializer_list<const char*> keys) {
    return [keys](YAML::Node& n) {
      for (const char* k : keys) n.remove(k);
    };
  };
  const std::string prefix = t.key == "paper" ? "" : t.key + "-";
  t.nominal =
      make_variant(task, yaml, prefix + "nominal", "tracking only: no disturbance, no noise",
                   drop({"disturbances", "noise"}));
  t.impulse = make_variant(task, yaml, prefix + "impulse", "the torque disturbance only (no noise)",
                           drop({"noise"}));
  t.noise = make_variant(task, yaml, prefix + "noise",
                         "the sensor noise only (no torque disturbance)", drop({"disturbances"}));
}

// Robustness (section 6 of the report): the nominal task on a different plant, or with a
// different realisation of the fractional operators in the controller.
void make_robustness_variants(Study& s) {
  const Variant& nominal_variant = s.tracks.back().nominal;  // the feasible task if there is one
  const YAML::Node nominal = YAML::Load(nominal_variant.yaml);
  auto with = [](const char* key, YAML::Node value) {
    return [key, value](YAML::Node& n) { n[key] = value; };
  };
  YAML::Node payload;
  payload["payload_mass"] = 35.0;
  payload["payload_com"] = std::vector<double>{0.0, 0.0, 0.1};
  const bool paper_robot = s.base.scenario.model_path.filename() == "fanuc_m710ic70.urdf";
  s.robustness_variants.push_back(make_variant(nominal_variant, nominal, "payload",
                                               std::string("plant carries 35 kg") +
                                                   (paper_robot ? " (half the rated 70 kg)" : "") +
                                                   " 0.1 m beyond the flange; controller unaware",
                                               with("mismatch", payload)));
  for (const double scale : {1.2, 0.8}) {
    YAML::Node m;
    m["link_mass_scale"] = std::vector<double>(s.base.scenario.dof(), scale);
    const std::string sign = scale > 1.0 ? "+20" : "-20";
    s.robustness_variants.push_back(make_variant(
        nominal_variant, nominal, scale > 1.0 ? "mass+20" : "mass-20",
        "plant link masses and inertias " + sign + " %; controller nominal", with("mismatch", m)));
  }
  for (const char* method : {"oustaloup", "refined-oustaloup", "gl"}) {
    YAML::Node op = YAML::Clone(nominal["operator"]);
    op["method"] = method;
    s.robustness_variants.push_back(make_variant(
        nominal_variant, nominal, std::string("op-") + method,
        std::string("controller's operators by the ") + method + " method", with("operator", op)));
  }
}

// The paper's task, and the feasible one when the reference needs more than a limit: the
// infeasible joints' limits raised to 1.1 × the peak the reference needs (rounded up to 10 N·m).
void make_tracks(Study& s) {
  const YAML::Node yaml = YAML::Load(s.base.yaml);
  Track paper;
  paper.key = "paper";
  paper.description = "the scenario as given";
  make_case_variants(paper, s.base, yaml);
  s.tracks.push_back(std::move(paper));
  if (s.feasibility.feasible) return;
  JointVector limit = s.base.scenario.effort_limit;
  std::string raised;
  for (int j = 0; j < limit.size(); ++j) {
    if (s.feasibility.margin(j) >= 0.0) continue;
    limit(j) = 10.0 * std::ceil(1.1 * s.feasibility.peak_torque(j) / 10.0);
    raised += (raised.empty() ? "" : ", ") + std::string("J") + std::to_string(j + 1) + " " +
              sig(s.base.scenario.effort_limit(j), 6) + " → " + sig(limit(j), 6) + " N·m";
  }
  YAML::Node limits = yaml["limits"] ? YAML::Clone(yaml["limits"]) : YAML::Node();
  limits["effort"] = std::vector<double>(limit.data(), limit.data() + limit.size());
  Track feasible;
  feasible.key = "feasible";
  feasible.description = "limits raised where the reference is infeasible (" + raised + ")";
  const Variant task = make_variant(s.base, yaml, "feasible", feasible.description,
                                    [&](YAML::Node& n) { n["limits"] = limits; });
  make_case_variants(feasible, task, YAML::Load(task.yaml));
  s.tracks.push_back(std::move(feasible));
}

std::array<double, 5> uniform_values(const Gains& g) {
  return {g.kp(0), g.ki(0), g.kd(0), g.lambda(0), g.mu(0)};
}

Gains to_gains(const std::array<double, 5>& v, int dof) {
  return Gains::uniform(dof, v[0], v[1], v[2], v[3], v[4]);
}

tuner::TuneOptions tune_options(const Study& s, bool iopid, const std::string& label) {
  tuner::TuneOptions o;
  o.global.algorithm = tuner::Algorithm::kGwo;
  o.global.population = s.options.budget.population;
  o.global.generations = s.options.budget.generations;
  o.global.seed = s.options.seed;
  o.global.threads = s.options.threads;
  o.global.stop = s.options.stop;
  const unsigned generations = o.global.generations;
  const auto status = s.options.status;
  if (status) {
    o.global.progress = [status, generations, label](const tuner::HistoryPoint& h) {
      std::ostringstream line;
      line << label << ": iteration " << h.iteration << "/" << generations << "  best J "
           << h.best_cost << "  " << h.fevals << " evaluations  " << h.wall_seconds << " s";
      status(line.str());
    };
  } else if (s.options.progress_log != nullptr) {
    auto deciles = std::make_shared<DecileProgress>(*s.options.progress_log, label);
    o.global.progress = [deciles, generations](const tuner::HistoryPoint& h) {
      deciles->update(h.iteration, generations, h.wall_seconds, "best J " + sig(h.best_cost, 4));
    };
  }
  o.problem.iopid = iopid;
  o.refine = true;
  o.refinement.max_evaluations = s.options.budget.refine_evaluations;
  return o;
}

void tune(Study& s, Track& t) {
  const auto nominal = std::make_shared<const Scenario>(t.nominal.scenario);
  const Budget& b = s.options.budget;
  std::ostringstream what;
  what << "GWO " << b.population << " wolves × " << b.generations << " iterations, then "
       << tuner::to_string(tuner::RefineOptions{}.method) << " (at most " << b.refine_evaluations
       << " simulations)";
  const std::string task = " [" + t.key + " task]";
  say(s, "[2/6] tuning FOPID on the tracking task" + task + ": " + what.str());
  t.fopid_options = tune_options(s, false, t.key + " task, FOPID tuning");
  tuner::Tune(t.fopid_options, nominal, &t.fopid_tune);
  say(s, "      FOPID: J " + sig(t.fopid_tune.best_evaluation.cost, 6) + " in " +
             sig(t.fopid_tune.wall_seconds, 3) + " s");
  say(s, "[2/6] tuning IOPID (λ = μ = 1)" + task + ": " + what.str());
  t.iopid_options = tune_options(s, true, t.key + " task, IOPID tuning");
  tuner::Tune(t.iopid_options, nominal, &t.iopid_tune);
  say(s, "      IOPID: J " + sig(t.iopid_tune.best_evaluation.cost, 6) + " in " +
             sig(t.iopid_tune.wall_seconds, 3) + " s");
  s.interrupted =
      s.interrupted || t.fopid_tune.global.interrupted || t.iopid_tune.global.interrupted;
  const int n = s.base.scenario.dof();
  t.gain_values[kFopid] = t.fopid_tune.best_gains;
  t.gain_values[kIopid] = t.iopid_tune.best_gains;
  t.gain_values[kTable2] = uniform_values(s.base.scenario.gains);
  for (int g = 0; g < kGainSets; ++g) t.gains[g] = to_gains(t.gain_values[g], n);
  t.gains[kTable2] = s.base.scenario.gains;  // as given, per joint
  const tuner::TuningProblem problem(nominal, t.fopid_options.problem);
  const std::array<double, 5>& t2 = t.gain_values[kTable2];
  t.table2_evaluation = problem.evaluate(pagmo::vector_double(t2.begin(), t2.end()));
}

CaseRun recorded_run(const Scenario& sc, const Gains& gains) {
  CaseRun c;
  SimulationOptions o;
  o.record = true;
  o.decimation = 1;
  c.result = simulate(sc, gains, o);
  const int n = sc.dof();
  const double h = sc.control_period;
  c.torque_variation = JointVector::Zero(n);
  c.torque_effort = JointVector::Zero(n);
  const std::vector<LogRow>& log = c.result.log;
  double last_outside = 0.0;
  for (std::size_t k = 0; k < log.size(); ++k) {
    const LogRow& r = log[k];
    if (k > 0) c.torque_variation += (r.tau_applied - log[k - 1].tau_applied).cwiseAbs();
    c.torque_effort += h * r.tau_applied.cwiseAbs();
    const double e = r.error.cwiseAbs().maxCoeff();
    if (e > kTightBand) last_outside = r.t + h;
    if (r.t >= 2.0 - 1e-12) c.max_error_after_2s = std::max(c.max_error_after_2s, e);
  }
  c.error_free_time = std::min(last_outside, log.empty() ? 0.0 : log.back().t);
  return c;
}

// Δe between two recorded runs of the same scenario length, sample by sample.
JointVector deviation(const CaseRun& disturbed, const CaseRun& nominal, std::size_t k) {
  return disturbed.result.log[k].error - nominal.result.log[k].error;
}

ImpulseResponse impulse_response(const Scenario& sc, const CaseRun& hit, const CaseRun& nominal) {
  ImpulseResponse r;
  const int n = sc.dof();
  r.peak_deviation = JointVector::Zero(n);
  r.recovery_time = JointVector::Zero(n);
  r.recovered.assign(n, false);
  if (sc.disturbances.empty()) return r;
  const TorqueDisturbance& d = sc.disturbances.front();
  r.start = d.start;
  r.end = d.start + (d.shape == DisturbanceShape::kPulse ? d.width : 0.0);
  for (int i = 0; i < n; ++i)
    if (d.torque(i) != 0.0) r.joints.push_back(i);
  const std::size_t rows = std::min(hit.result.log.size(), nominal.result.log.size());
  for (std::size_t k = 0; k < rows; ++k) {
    if (hit.result.log[k].t < r.start) continue;
    r.peak_deviation = r.peak_deviation.cwiseMax(deviation(hit, nominal, k).cwiseAbs());
  }
  for (const int i : r.joints) {
    const double band = std::max(0.1 * r.peak_deviation(i), 1e-6);
    double last_outside = r.start;
    for (std::size_t k = 0; k < rows; ++k) {
      const double t = hit.result.log[k].t;
      if (t >= r.start && std::abs(deviation(hit, nominal, k)(i)) > band) last_outside = t;
    }
    const double end = rows ? hit.result.log[rows - 1].t : 0.0;
    r.recovered[i] = last_outside < end && !hit.result.metrics.diverged;
    r.recovery_time(i) = last_outside - r.start;
  }
  return r;
}

NoiseResponse noise_response(const Scenario& sc, const CaseRun& noisy, const CaseRun& nominal) {
  NoiseResponse r;
  const int n = sc.dof();
  r.noise_std = JointVector::Zero(n);
  r.rms_deviation = JointVector::Zero(n);
  r.rms_torque_change = JointVector::Zero(n);
  if (sc.noise.empty()) return r;
  const SensorNoise& spec = sc.noise.front();
  r.start = spec.start;
  r.end = spec.end;
  r.joints = spec.joints;
  for (const int i : r.joints) r.noise_std(i) = spec.std_dev(i);
  const std::size_t rows = std::min(noisy.result.log.size(), nominal.result.log.size());
  long count = 0;
  for (std::size_t k = 0; k < rows; ++k) {
    const double t = noisy.result.log[k].t;
    if (t < r.start || t >= r.end) continue;
    ++count;
    r.rms_deviation += deviation(noisy, nominal, k).cwiseAbs2();
    r.rms_torque_change +=
        (noisy.result.log[k].tau_applied - nominal.result.log[k].tau_applied).cwiseAbs2();
  }
  if (count > 0) {
    r.rms_deviation = (r.rms_deviation / static_cast<double>(count)).cwiseSqrt();
    r.rms_torque_change = (r.rms_torque_change / static_cast<double>(count)).cwiseSqrt();
  }
  return r;
}

void closed_loop_runs(const Study& s, Track& t) {
  say(s, "[3/6] closed-loop runs [" + t.key +
             " task]: tracking, impulse, noise × FOPID, IOPID, "
             "Table 2");
  const std::array<const Scenario*, 3> variants{&t.nominal.scenario, &t.impulse.scenario,
                                                &t.noise.scenario};
  Scenario with_anti_windup = t.nominal.scenario;
  with_anti_windup.anti_windup = {AntiWindupMethod::kBackCalculation, kAntiWindupTrackingTime};
  tuner::parallel_for(4 * kGainSets, s.options.threads, [&](std::size_t job) {
    const std::size_t v = job / kGainSets, g = job % kGainSets;
    if (v < 3) {
      t.cases[v][g] = recorded_run(*variants[v], t.gains[g]);
    } else {
      t.anti_windup[g] = simulate(with_anti_windup, t.gains[g]).metrics;
    }
  });
  for (int g = 0; g < kGainSets; ++g) {
    t.impulse_response[g] = impulse_response(t.impulse.scenario, t.cases[1][g], t.cases[0][g]);
    t.noise_response[g] = noise_response(t.noise.scenario, t.cases[2][g], t.cases[0][g]);
  }
}

void compare_optimisers(Study& s) {
  const Budget& b = s.options.budget;
  std::ostringstream what;
  what << "[4/6] optimisers on the FOPID problem: " << s.options.comparison.size()
       << " algorithms × " << b.compare_seeds << " seeds, " << b.compare_population << " × ("
       << b.compare_generations
       << " + 1) evaluations each, one thread, its own problem and CPU-time clock per run";
  say(s, what.str());
  const auto nominal = std::make_shared<const Scenario>(s.tracks[0].nominal.scenario);
  s.comparison.clear();
  for (const tuner::Algorithm a : s.options.comparison)
    for (unsigned seed = 1; seed <= b.compare_seeds; ++seed)
      s.comparison.push_back({a, seed, {}, {}, 0.0});
  std::atomic<std::size_t> done{0};
  std::optional<DecileProgress> deciles;
  if (!s.options.status && s.options.progress_log != nullptr)
    deciles.emplace(*s.options.progress_log, "optimiser comparison, runs");
  std::mutex deciles_mutex;
  const auto start = std::chrono::steady_clock::now();
  tuner::parallel_for(s.comparison.size(), s.options.threads, [&](std::size_t i) {
    ComparisonRun& run = s.comparison[i];
    // Its own problem: the operator-bank cache is not shared with the other runs.
    const pagmo::problem problem{tuner::TuningProblem(nominal, s.tracks[0].fopid_options.problem)};
    tuner::GlobalOptions o;
    o.algorithm = run.algorithm;
    o.population = b.compare_population;
    o.generations = b.compare_generations;
    o.seed = run.seed;
    o.threads = 1;
    o.stop = s.options.stop;
    // One thread: every evaluation (and the progress call after each iteration) runs on this
    // thread, so its CPU clock times the run alone.
    const double cpu_start = thread_cpu_seconds();
    o.progress = [&run, cpu_start](const tuner::HistoryPoint&) {
      run.cpu_seconds.push_back(thread_cpu_seconds() - cpu_start);
    };
    tuner::SolveGlobal(o, problem, &run.summary);
    run.cpu_total = thread_cpu_seconds() - cpu_start;
    const std::size_t finished = ++done;
    if (s.options.status) {
      s.options.status("comparison: " + std::to_string(finished) + "/" +
                       std::to_string(s.comparison.size()) + " runs done");
    } else if (deciles) {
      const std::lock_guard<std::mutex> lock(deciles_mutex);
      deciles->update(
          finished, s.comparison.size(),
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
  });
  for (const ComparisonRun& r : s.comparison)
    s.interrupted = s.interrupted || r.summary.interrupted;
}

void robustness(Study& s) {
  say(s, "[5/6] robustness: " + std::to_string(s.robustness_variants.size()) +
             " plant / operator variants × 3 gain sets");
  s.robustness.assign(s.robustness_variants.size(), {});
  tuner::parallel_for(
      s.robustness_variants.size() * kGainSets, s.options.threads, [&](std::size_t job) {
        const std::size_t v = job / kGainSets, g = job % kGainSets;
        s.robustness[v].variant = s.robustness_variants[v].key;
        s.robustness[v].metrics[g] =
            simulate(s.robustness_variants[v].scenario, s.tracks.back().gains[g]).metrics;
      });
}

}  // namespace

void run_stages(Study& s) {
  const auto start = std::chrono::steady_clock::now();
  s.base = read_base(s.options.scenario);
  say(s, "[1/6] feasibility of the reference under the torque limits");
  s.feasibility = check_feasibility(s.base.scenario);
  make_tracks(s);
  make_robustness_variants(s);
  for (Track& t : s.tracks) {
    tune(s, t);
    closed_loop_runs(s, t);
  }
  if (!stopped(s)) compare_optimisers(s);
  robustness(s);
  s.interrupted = s.interrupted || stopped(s);
  for (Track& t : s.tracks) {
    t.claims = evaluate_claims(s, t);
    for (Claim& c : t.claims) c.task = t.key;
  }
  s.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace fopid::paper
