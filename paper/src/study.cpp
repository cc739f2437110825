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
#include <optional>
#include <sstream>
#include <system_error>

#include <yaml-cpp/yaml.h>

#include "fopid/progress.hpp"
#include "fopid/tuner/parallel.hpp"
#include "fopid/tuner/side_by_side.hpp"
#include "study.hpp"

namespace fopid::paper {

Budget quick_budget() {
  Budget b;
  b.population = 6;
  b.generations = 3;
  b.restarts = 2;
  b.refine_evaluations = 20;
  b.compare_population = 6;
  b.compare_generations = 2;
  b.compare_seeds = 2;
  b.sensitivity_population = 6;
  b.sensitivity_generations = 2;
  b.sensitivity_refine_evaluations = 10;
  b.robust_population = 4;
  b.robust_generations = 2;
  // The start, then a BOBYQA round needs 2n + 2 = 12 (5 gains; refine.cpp): fewer never refine.
  b.robust_refine_evaluations = 16;
  return b;
}

namespace {

// %.{digits}g: numbers in progress lines and descriptions, for people.
std::string sig(double v, int digits) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}

// CPU time of the whole process (every thread), s: with the comparison's runs one at a time
// (--serial-comparison), while one runs this is its time alone, however many threads its
// batches use.
double process_cpu_seconds() {
  timespec t{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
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
  if (!yaml["noise"] || !yaml["noise"].IsSequence() || yaml["noise"].size() == 0) return;
  // The other velocity measurement: differentiated if the scenario's is clean, and back.
  const bool differentiated =
      !t.noise.scenario.noise.empty() &&
      t.noise.scenario.noise.front().velocity == VelocityMeasurement::kDifferentiated;
  const std::string other = differentiated ? "clean" : "differentiated";
  const auto measure = [other, differentiated](bool zero_noise) {
    return [other, differentiated, zero_noise](YAML::Node& n) {
      n.remove("disturbances");
      for (std::size_t i = 0; i < n["noise"].size(); ++i) {
        YAML::Node e = n["noise"][i];
        e["velocity"] = other;
        if (differentiated) e.remove("velocity_cutoff");
        if (zero_noise) e["std"] = 0.0;
      }
    };
  };
  t.noise_other = make_variant(task, yaml, prefix + "noise-" + other,
                               "the sensor noise only, velocity measured " + other, measure(false));
  t.noise_other_reference = make_variant(
      task, yaml, prefix + "noise-" + other + "-reference",
      "no noise (σ = 0), velocity measured " + other + " (the reference of noise-" + other + ")",
      measure(true));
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
  o.restarts = std::max(1u, s.options.budget.restarts);
  const unsigned generations = o.global.generations;
  // Progress over all the restarts: a restart's iterations count from 0 again.
  struct Count {
    unsigned long long calls = 0;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  };
  const auto count = std::make_shared<Count>();
  const unsigned long long total = static_cast<unsigned long long>(o.restarts) *
                                   (static_cast<unsigned long long>(generations) + 1);
  const unsigned restarts = o.restarts;
  const auto status = s.options.status;
  if (status) {
    o.global.progress = [status, generations, restarts, label,
                         count](const tuner::HistoryPoint& h) {
      const unsigned long long run = count->calls++ / (generations + 1ull) + 1;
      std::ostringstream line;
      line << label << ": seed " << run << "/" << restarts << ", iteration " << h.iteration << "/"
           << generations << "  best J " << h.best_cost << "  " << h.wall_seconds << " s";
      status(line.str());
    };
  } else if (s.options.progress_log != nullptr) {
    auto deciles = std::make_shared<DecileProgress>(*s.options.progress_log, label);
    o.global.progress = [deciles, total, count](const tuner::HistoryPoint& h) {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - count->start).count();
      deciles->update(++count->calls, total, elapsed, "best J of this seed " + sig(h.best_cost, 4));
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
  what << std::max(1u, b.restarts) << " seeds × (GWO " << b.population << " wolves × "
       << b.generations << " iterations, then " << tuner::to_string(tuner::RefineOptions{}.method)
       << ", at most " << b.refine_evaluations << " simulations), the best kept";
  const std::string task = " [" + t.key + " task]";
  say(s, "[2/8] tuning FOPID on the tracking task" + task + ": " + what.str());
  t.fopid_options = tune_options(s, false, t.key + " task, FOPID tuning");
  tuner::Tune(t.fopid_options, nominal, &t.fopid_tune);
  const auto spread = [](const tuner::TuneSummary& tune) {
    const RestartSpread r = restart_spread(tune);
    return "J " + sig(tune.best_evaluation.cost, 6) + " (over " + std::to_string(r.runs) +
           " seeds: median " + sig(r.median, 4) + ", worst " + sig(r.worst, 4) + ") in " +
           sig(tune.wall_seconds, 3) + " s";
  };
  say(s, "      FOPID: " + spread(t.fopid_tune));
  say(s, "[2/8] tuning IOPID (λ = μ = 1)" + task + ": " + what.str());
  t.iopid_options = tune_options(s, true, t.key + " task, IOPID tuning");
  tuner::Tune(t.iopid_options, nominal, &t.iopid_tune);
  say(s, "      IOPID: " + spread(t.iopid_tune));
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
  say(s, "[3/8] closed-loop runs [" + t.key +
             " task]: tracking, impulse, noise × FOPID, IOPID, "
             "Table 2");
  const std::array<const Scenario*, 3> variants{&t.nominal.scenario, &t.impulse.scenario,
                                                &t.noise.scenario};
  Scenario with_anti_windup = t.nominal.scenario;
  with_anti_windup.anti_windup = {AntiWindupMethod::kBackCalculation, kAntiWindupTrackingTime};
  const bool other = !t.noise_other.key.empty();
  tuner::parallel_for((other ? 6 : 4) * kGainSets, s.options.threads, [&](std::size_t job) {
    const std::size_t v = job / kGainSets, g = job % kGainSets;
    if (v < 3) {
      t.cases[v][g] = recorded_run(*variants[v], t.gains[g]);
    } else if (v == 3) {
      t.anti_windup[g] = simulate(with_anti_windup, t.gains[g]).metrics;
    } else {
      t.noise_other_cases[v - 4][g] = recorded_run(
          v == 4 ? t.noise_other_reference.scenario : t.noise_other.scenario, t.gains[g]);
    }
  });
  for (int g = 0; g < kGainSets; ++g) {
    t.impulse_response[g] = impulse_response(t.impulse.scenario, t.cases[1][g], t.cases[0][g]);
    t.noise_response[g] = noise_response(t.noise.scenario, t.cases[2][g], t.cases[0][g]);
    if (other)
      t.noise_other_response[g] = noise_response(t.noise_other.scenario, t.noise_other_cases[1][g],
                                                 t.noise_other_cases[0][g]);
  }
}

// A comparison run's optimiser, budget and seed.
tuner::GlobalOptions comparison_options(const Budget& b, const ComparisonRun& run) {
  tuner::GlobalOptions o;
  o.algorithm = run.algorithm;
  o.population = b.compare_population;
  o.generations = b.compare_generations;
  o.seed = run.seed;
  return o;
}

// The runs side by side (the default): every algorithm on every seed at once, each run on its
// own fresh copy of the problem, the candidates of a round simulated in one batch
// (fopid/tuner/side_by_side.hpp); CPU time per run = its own thread + its share of the rounds.
void compare_side_by_side(Study& s, const std::shared_ptr<const Scenario>& nominal) {
  const Budget& b = s.options.budget;
  std::vector<tuner::GlobalOptions> runs;
  for (const ComparisonRun& run : s.comparison) {
    runs.push_back(comparison_options(b, run));
  }
  // Progress: the runs advance together, so the share of evaluations done over every run.
  std::optional<DecileProgress> deciles;
  if (!s.options.status && s.options.progress_log != nullptr)
    deciles.emplace(*s.options.progress_log, "optimiser comparison, evaluations");
  const unsigned long long total = static_cast<unsigned long long>(runs.size()) *
                                   b.compare_population * (b.compare_generations + 1);
  unsigned long long done = 0;
  std::vector<unsigned long long> seen(runs.size(), 0);
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < runs.size(); ++k) {
    runs[k].progress = [&, k](const tuner::HistoryPoint& h) {  // called one at a time
      done += h.fevals - seen[k];
      seen[k] = h.fevals;
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (s.options.status) {
        s.options.status("comparison: " + std::to_string(std::min(done, total)) + "/" +
                         std::to_string(total) + " evaluations");
      } else if (deciles) {
        deciles->update(std::min(done, total), total, wall);
      }
    };
  }
  tuner::SideBySideOptions options;
  options.threads = s.options.threads;
  options.stop = s.options.stop;
  tuner::SideBySideSummary summary;
  tuner::SolveSideBySide(options, tuner::TuningProblem(nominal, s.tracks[0].fopid_options.problem),
                         runs, &summary);
  for (std::size_t k = 0; k < runs.size(); ++k) {
    ComparisonRun& run = s.comparison[k];
    tuner::SideBySideRun& out = summary.runs[k];
    run.summary = std::move(out.global);
    run.cpu_seconds = std::move(out.cpu_seconds);
    run.cpu_total = out.cpu_total;
    run.own_cpu = out.own_cpu_seconds;
  }
  s.comparison_rounds = summary.rounds;
  s.comparison_candidates = summary.candidates;
  s.comparison_simulated = summary.simulated;
  s.comparison_wall = summary.wall_seconds;
}

// One run at a time (--serial-comparison), so that no run shares the machine with another: the
// process's CPU time over the run is the run's (all the threads of its batched evaluations,
// which GWO and PSO use and sga, de and cmaes, serial inside pagmo, do not), and its wall time
// is not confounded by a neighbour.
void compare_one_at_a_time(Study& s, const std::shared_ptr<const Scenario>& nominal) {
  const Budget& b = s.options.budget;
  std::optional<DecileProgress> deciles;
  if (!s.options.status && s.options.progress_log != nullptr)
    deciles.emplace(*s.options.progress_log, "optimiser comparison, runs");
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < s.comparison.size() && !stopped(s); ++i) {
    ComparisonRun& run = s.comparison[i];
    // Its own problem: the operator-bank cache is not shared with the other runs.
    const pagmo::problem problem{tuner::TuningProblem(nominal, s.tracks[0].fopid_options.problem)};
    tuner::GlobalOptions o = comparison_options(b, run);
    o.threads = s.options.threads;
    o.stop = s.options.stop;
    const double cpu_start = process_cpu_seconds();
    o.progress = [&run, cpu_start](const tuner::HistoryPoint&) {
      run.cpu_seconds.push_back(process_cpu_seconds() - cpu_start);
    };
    tuner::SolveGlobal(o, problem, &run.summary);
    run.cpu_total = process_cpu_seconds() - cpu_start;
    if (s.options.status) {
      s.options.status("comparison: " + std::to_string(i + 1) + "/" +
                       std::to_string(s.comparison.size()) + " runs done");
    } else if (deciles) {
      deciles->update(
          i + 1, s.comparison.size(),
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
  }
  s.comparison_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void compare_optimisers(Study& s) {
  const Budget& b = s.options.budget;
  std::ostringstream what;
  what << "[6/8] optimisers on the FOPID problem: " << s.options.comparison.size()
       << " algorithms × " << b.compare_seeds << " seeds, " << b.compare_population << " × ("
       << b.compare_generations << " + 1) evaluations each, "
       << (s.options.serial_comparison ? "one run at a time" : "every run side by side")
       << ", its own problem, timed by CPU time";
  say(s, what.str());
  const auto nominal = std::make_shared<const Scenario>(s.tracks[0].nominal.scenario);
  s.comparison.clear();
  // Seed by seed, every algorithm on each: a run stopped early (Ctrl-C) one at a time still
  // compares the algorithms on the same seeds.
  for (unsigned seed = 1; seed <= b.compare_seeds; ++seed)
    for (const tuner::Algorithm a : s.options.comparison)
      s.comparison.push_back({a, seed, {}, {}, 0.0, 0.0});
  if (s.options.serial_comparison) {
    compare_one_at_a_time(s, nominal);
  } else {
    compare_side_by_side(s, nominal);
  }
  // Ctrl-C: runs not started and the run cut short are dropped (a shorter run would bias its
  // algorithm's statistics); the study is marked interrupted.
  for (const ComparisonRun& r : s.comparison)
    s.interrupted = s.interrupted || r.summary.interrupted;
  s.comparison.erase(std::remove_if(s.comparison.begin(), s.comparison.end(),
                                    [](const ComparisonRun& r) {
                                      return r.summary.history.empty() || r.summary.interrupted;
                                    }),
                     s.comparison.end());
}

// The FOPID on the paper's task tuned again with w = 1, 10, 100 (a smaller budget, one seed):
// how much the penalty weight, never varied in the paper, moves the gains and the trade-off.
void sensitivity(Study& s) {
  const Budget& b = s.options.budget;
  say(s, "[4/8] penalty-weight sensitivity: FOPID tuned with w = 1, 10, 100, GWO " +
             std::to_string(b.sensitivity_population) + " × " +
             std::to_string(b.sensitivity_generations) + " then at most " +
             std::to_string(b.sensitivity_refine_evaluations) + " refinement simulations");
  const auto nominal = std::make_shared<const Scenario>(s.tracks[0].nominal.scenario);
  s.sensitivity.clear();
  for (const double w : kSensitivityWeights) {
    if (stopped(s)) break;
    tuner::TuneOptions o;
    o.global.population = b.sensitivity_population;
    o.global.generations = b.sensitivity_generations;
    o.global.seed = s.options.seed;
    o.global.threads = s.options.threads;
    o.global.stop = s.options.stop;
    o.problem = s.tracks[0].fopid_options.problem;
    o.problem.penalty_weight = w;
    o.refinement.max_evaluations = b.sensitivity_refine_evaluations;
    SensitivityRow row;
    row.weight = w;
    tuner::Tune(o, nominal, &row.tune);
    s.interrupted = s.interrupted || row.tune.global.interrupted;
    s.sensitivity.push_back(std::move(row));
  }
}

// The FOPID tuned for the worst J over the nominal plant and the robustness stage's plant
// variants (beyond the paper). The variants' `mismatch` nodes are copied from their own YAML, so
// the robust objective and the robustness table run the same plants by construction.
void robust_tuning(Study& s) {
  const Budget& b = s.options.budget;
  const Track& t = s.tracks.back();
  RobustTuning& rt = s.robust_tuning;
  YAML::Node variants(YAML::NodeType::Sequence);
  YAML::Node nominal_plant;
  nominal_plant["name"] = "nominal";
  variants.push_back(nominal_plant);
  rt.plants.clear();
  for (const Variant& v : s.robustness_variants) {
    const YAML::Node mismatch = YAML::Load(v.yaml)["mismatch"];
    if (!mismatch) continue;  // an operator variant: the controller differs, not the plant
    YAML::Node plant;
    plant["name"] = v.key;
    plant["mismatch"] = mismatch;
    variants.push_back(plant);
    rt.plants.push_back(v.key);
  }
  YAML::Node robust;
  robust["aggregate"] = to_string(RobustAggregate::kWorst);
  robust["variants"] = variants;
  rt.scenario = make_variant(t.nominal, YAML::Load(t.nominal.yaml), "robust",
                             "tracking only, tuned for the worst J over the nominal plant and " +
                                 std::to_string(rt.plants.size()) + " plant variants",
                             [&](YAML::Node& n) { n["robust"] = robust; });
  std::ostringstream what;
  what << "[5/8] robust tuning [" << t.key << " task]: FOPID for the worst J over "
       << variants.size() << " plants (nominal";
  for (const std::string& p : rt.plants) what << ", " << p;
  what << "), GWO " << b.robust_population << " × " << b.robust_generations << " then at most "
       << b.robust_refine_evaluations << " refinement simulations, seed " << s.options.seed;
  say(s, what.str());
  tuner::TuneOptions& o = rt.options;
  o.global.algorithm = tuner::Algorithm::kGwo;
  o.global.population = b.robust_population;
  o.global.generations = b.robust_generations;
  o.global.seed = s.options.seed;
  o.global.threads = s.options.threads;
  o.global.stop = s.options.stop;
  o.problem = t.fopid_options.problem;  // the same cost, penalty and box as the nominal FOPID
  o.refine = true;
  o.refinement.max_evaluations = b.robust_refine_evaluations;
  const auto scenario = std::make_shared<const Scenario>(rt.scenario.scenario);
  const double cpu_start = process_cpu_seconds();
  tuner::Tune(o, scenario, &rt.tune);
  const tuner::TuningProblem problem(scenario, o.problem);
  const std::array<double, 5>& nominal_tuned = t.gain_values[kFopid];
  rt.nominal_tuned =
      problem.evaluate(pagmo::vector_double(nominal_tuned.begin(), nominal_tuned.end()));
  rt.cpu_seconds = process_cpu_seconds() - cpu_start;
  rt.gains = to_gains(rt.tune.best_gains, s.base.scenario.dof());
  rt.tuned = true;
  s.interrupted = s.interrupted || rt.tune.global.interrupted;
  say(s, "      robust FOPID: worst J " + sig(rt.tune.best_evaluation.cost, 6) +
             " (nominal-tuned FOPID " + sig(rt.nominal_tuned.cost, 6) + ") in " +
             sig(rt.tune.wall_seconds, 3) + " s, " + sig(rt.cpu_seconds, 3) + " s CPU");
}

void robustness(Study& s) {
  const RobustTuning& rt = s.robust_tuning;
  const std::size_t sets = kGainSets + (rt.tuned ? 1 : 0);  // the robust-tuned FOPID last
  const std::size_t variants = s.robustness_variants.size();
  say(s, "[7/8] robustness: " + std::to_string(variants) + " plant / operator variants × " +
             std::to_string(sets) + " gain sets");
  s.robustness.assign(variants, {});
  for (std::size_t v = 0; v < variants; ++v) {
    s.robustness[v].variant = s.robustness_variants[v].key;
    s.robustness[v].has_robust_tuned = rt.tuned;
  }
  const Track& t = s.tracks.back();
  // The last job, with the robust-tuned gains: the tracking variant itself (the nominal row).
  tuner::parallel_for(
      variants * sets + (rt.tuned ? 1 : 0), s.options.threads, [&](std::size_t job) {
        if (job == variants * sets) {
          s.robust_tuning.nominal_run = simulate(t.nominal.scenario, rt.gains).metrics;
          return;
        }
        const std::size_t v = job / sets, g = job % sets;
        const Scenario& sc = s.robustness_variants[v].scenario;
        if (g < kGainSets)
          s.robustness[v].metrics[g] = simulate(sc, t.gains[g]).metrics;
        else
          s.robustness[v].robust_tuned = simulate(sc, rt.gains).metrics;
      });
}

}  // namespace

RestartSpread restart_spread(const tuner::TuneSummary& tune) {
  std::vector<double> j;
  for (const tuner::RestartRun& r : tune.restarts) j.push_back(r.refined ? r.refined_cost : r.cost);
  if (j.empty()) j.push_back(tune.best_evaluation.cost);
  std::sort(j.begin(), j.end());
  RestartSpread out;
  out.runs = j.size();
  out.best = j.front();
  out.worst = j.back();
  const std::size_t m = j.size() / 2;
  out.median = j.size() % 2 ? j[m] : 0.5 * (j[m - 1] + j[m]);
  return out;
}

void run_stages(Study& s) {
  const auto start = std::chrono::steady_clock::now();
  s.base = read_base(s.options.scenario);
  say(s, "[1/8] feasibility of the reference under the torque limits");
  s.feasibility = check_feasibility(s.base.scenario);
  make_tracks(s);
  make_robustness_variants(s);
  for (Track& t : s.tracks) {
    tune(s, t);
    closed_loop_runs(s, t);
  }
  if (!stopped(s)) sensitivity(s);
  // Before the comparison (the longest stage), so a Ctrl-C there keeps it.
  if (!stopped(s)) robust_tuning(s);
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
