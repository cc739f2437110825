// The files of `fopid paper` (fopid/paper/paper.hpp): data CSVs, results.json, report.md.
// Every file is written to a temporary name in its folder, and only when all are written are
// they renamed into place (rdyn::write_files_atomically), report.md last: a folder never holds
// a truncated file, and a run that fails or is killed while writing leaves the previous files.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <ceres/version.h>
#include <pagmo/config.hpp>

#include "comparison.hpp"
#include "fopid/cli.hpp"
#include "fopid/json.hpp"
#include "fopid/tuner/parallel.hpp"
#include "rdyn/generator.hpp"
#include "rdyn/io.hpp"
#include "study.hpp"

#ifndef FOPID_VERSION
#define FOPID_VERSION "unknown"
#endif

namespace fopid::paper {

namespace {

// Every this many control steps a row of the per-figure CSVs (5 ms at h = 1 ms).
constexpr std::size_t kCsvStride = 5;
// The robust-tuned FOPID in data/robustness.csv and results.json's robustness rows.
constexpr const char* kRobustTunedKey = "fopid_robust";

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return v > 0 ? "∞" : "NaN";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

std::string sig(double v, int digits = 4) {
  if (!std::isfinite(v)) return v > 0 ? "∞" : "NaN";
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

// Data CSVs read back to the same doubles (the report's tables round for people instead).
std::string csv_number(double v) {
  return json::shortest(v);
}

std::string versions_text() {
  std::ostringstream s;
  s << "fopid " << FOPID_VERSION << ", urdf2dyn generator " << rdyn::kGeneratorVersion << ", Eigen "
    << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION << ", Ceres "
    << CERES_VERSION_STRING << ", pagmo " << PAGMO_VERSION << ", compiler " << __VERSION__;
  return s.str();
}

// Concatenation by appending (g++ 12 warns falsely (-Wrestrict) on "literal" + std::string).
template <class... Parts>
std::string cat(const Parts&... parts) {
  std::string s;
  ((s += parts), ...);
  return s;
}

// A cell's text with its table separators escaped ("|" -> "\\|", unless already escaped).
std::string escape_cell(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '|' && (i == 0 || text[i - 1] != '\\')) out += '\\';
    out += text[i];
  }
  return out;
}

// A Markdown table; columns after the first are right-aligned (numbers) unless `text`.
std::string table(const std::vector<std::string>& header,
                  const std::vector<std::vector<std::string>>& rows, bool text = false) {
  std::string t = "|";
  for (const std::string& h : header) t += cat(" ", escape_cell(h), " |");
  t += "\n|";
  for (std::size_t i = 0; i < header.size(); ++i) t += i == 0 || text ? "---|" : "---:|";
  t += "\n";
  for (const auto& r : rows) {
    t += "|";
    for (const std::string& cell : r) t += cat(" ", escape_cell(cell), " |");
    t += "\n";
  }
  return t;
}

std::string joint_label(int j) {
  return cat("J", std::to_string(j + 1));
}

const Scenario& case_scenario(const Track& t, std::size_t v) {
  return v == 0 ? t.nominal.scenario : v == 1 ? t.impulse.scenario : t.noise.scenario;
}

// File and figure names: the paper's task unprefixed, other tasks prefixed with their key.
std::string prefixed(const Track& t, const std::string& name) {
  return t.key == "paper" ? name : cat(t.key, "-", name);
}

// ---- data/*.csv --------------------------------------------------------------------------

std::string closed_loop_csv(const Track& t, std::size_t v) {
  const Scenario& sc = case_scenario(t, v);
  const int n = sc.dof();
  std::ostringstream c;
  c << "t";
  for (int j = 0; j < n; ++j) c << ",qd_" << j + 1;
  if (v == 1)
    for (int j = 0; j < n; ++j) c << ",tau_ext_" << j + 1;
  for (int g = 0; g < kGainSets; ++g) {
    for (const char* q : {"q", "e", "tau", "taucmd"})
      for (int j = 0; j < n; ++j) c << "," << kGainSetKey[g] << "_" << q << "_" << j + 1;
    if (v == 2)
      for (int j = 0; j < n; ++j) c << "," << kGainSetKey[g] << "_qm_" << j + 1;
  }
  c << "\n";
  std::size_t rows = t.cases[v][0].result.log.size();
  for (int g = 1; g < kGainSets; ++g) rows = std::min(rows, t.cases[v][g].result.log.size());
  JointVector tau_ext(n);
  for (std::size_t k = 0; k < rows; k += kCsvStride) {
    const LogRow& first = t.cases[v][0].result.log[k];
    c << csv_number(first.t);
    for (int j = 0; j < n; ++j) c << "," << csv_number(first.q_desired(j));
    if (v == 1) {
      disturbance_torque(sc.disturbances, std::lround(first.t / sc.control_period),
                         sc.control_period, tau_ext);
      for (int j = 0; j < n; ++j) c << "," << csv_number(tau_ext(j));
    }
    for (int g = 0; g < kGainSets; ++g) {
      const LogRow& r = t.cases[v][g].result.log[k];
      for (const JointVector* x : {&r.q, &r.error, &r.tau_applied, &r.tau_commanded})
        for (int j = 0; j < n; ++j) c << "," << csv_number((*x)(j));
      if (v == 2)
        for (int j = 0; j < n; ++j) c << "," << csv_number(r.q_measured(j));
    }
    c << "\n";
  }
  return c.str();
}

std::string feasibility_csv(const Study& s) {
  std::ostringstream c;
  c << "joint,name,peak_required_Nm,at_s,limit_Nm,margin_Nm\n";
  const FeasibilityReport& f = s.feasibility;
  for (int j = 0; j < s.base.scenario.dof(); ++j) {
    c << j + 1 << "," << s.base.scenario.model->info().joint_names[j] << ","
      << csv_number(f.peak_torque(j)) << "," << csv_number(f.peak_time(j)) << ","
      << csv_number(f.limit(j)) << "," << csv_number(f.margin(j)) << "\n";
  }
  return c.str();
}

std::string metrics_csv(const Study& s) {
  std::ostringstream c;
  c << "task,variant,gains,joint,settling_time_s,settled,max_abs_error_rad,peak_torque_commanded_"
       "Nm,"
       "peak_torque_applied_Nm,torque_limit_Nm,saturated_time_s,torque_variation_Nm,"
       "torque_effort_Nms\n";
  for (const Track& t : s.tracks) {
    for (std::size_t v = 0; v < 3; ++v) {
      for (int g = 0; g < kGainSets; ++g) {
        const CaseRun& r = t.cases[v][g];
        const Metrics& m = r.result.metrics;
        for (int j = 0; j < s.base.scenario.dof(); ++j) {
          c << t.key << "," << kCaseVariantKey[v] << "," << kGainSetKey[g] << "," << j + 1 << ","
            << csv_number(m.settling_time(j)) << "," << (m.settled[j] ? 1 : 0) << ","
            << csv_number(m.max_abs_error(j)) << "," << csv_number(m.peak_torque_commanded(j))
            << "," << csv_number(m.peak_torque_applied(j)) << ","
            << csv_number(t.nominal.scenario.effort_limit(j)) << ","
            << csv_number(m.saturated_time(j)) << "," << csv_number(r.torque_variation(j)) << ","
            << csv_number(r.torque_effort(j)) << "\n";
        }
      }
    }
  }
  return c.str();
}

std::string tuning_history_csv(const Study& s) {
  std::ostringstream c;
  c << "task,gains,iteration,fevals,best_cost,wall_seconds\n";
  for (const Track& t : s.tracks) {
    for (const auto* tune : {&t.fopid_tune, &t.iopid_tune}) {
      const char* key = tune == &t.fopid_tune ? "fopid" : "iopid";
      for (const tuner::HistoryPoint& h : tune->global.history)
        c << t.key << "," << key << "," << h.iteration << "," << h.fevals << ","
          << csv_number(h.best_cost) << "," << csv_number(h.wall_seconds) << "\n";
    }
  }
  return c.str();
}

std::string comparison_runs_csv(const Study& s) {
  std::ostringstream c;
  c << "algorithm,seed,iteration,fevals,best_cost,wall_seconds,cpu_seconds\n";
  for (const ComparisonRun& r : s.comparison)
    for (std::size_t k = 0; k < r.summary.history.size(); ++k) {
      const tuner::HistoryPoint& h = r.summary.history[k];
      c << tuner::to_string(r.algorithm) << "," << r.seed << "," << h.iteration << "," << h.fevals
        << "," << csv_number(h.best_cost) << "," << csv_number(h.wall_seconds) << ","
        << csv_number(k < r.cpu_seconds.size() ? r.cpu_seconds[k] : r.cpu_total) << "\n";
    }
  return c.str();
}

// Per algorithm and iteration: median, min and max over the seeds of the best J so far, and
// the median evaluations, wall time and thread CPU time.
std::string comparison_summary_csv(const Study& s) {
  std::ostringstream c;
  c << "algorithm,iteration,runs,fevals,median_best_cost,min_best_cost,max_best_cost,"
       "median_wall_seconds,median_cpu_seconds\n";
  for (const tuner::Algorithm a : s.options.comparison) {
    for (unsigned it = 0;; ++it) {
      std::vector<double> cost, wall, cpu, fevals;
      for (const ComparisonRun& r : s.comparison) {
        if (r.algorithm != a || it >= r.summary.history.size()) continue;
        const tuner::HistoryPoint& h = r.summary.history[it];
        cost.push_back(h.best_cost);
        wall.push_back(h.wall_seconds);
        cpu.push_back(it < r.cpu_seconds.size() ? r.cpu_seconds[it] : r.cpu_total);
        fevals.push_back(static_cast<double>(h.fevals));
      }
      if (cost.empty()) break;
      c << tuner::to_string(a) << "," << it << "," << cost.size() << ","
        << csv_number(median(fevals)) << "," << csv_number(median(cost)) << ","
        << csv_number(*std::min_element(cost.begin(), cost.end())) << ","
        << csv_number(*std::max_element(cost.begin(), cost.end())) << ","
        << csv_number(median(wall)) << "," << csv_number(median(cpu)) << "\n";
    }
  }
  return c.str();
}

std::string robustness_csv(const Study& s) {
  std::ostringstream c;
  c << "variant,gains,itae,iae,max_settling_time_s,all_settled,saturated_time_s,energy_J,"
       "diverged\n";
  const auto row = [&c](const std::string& variant, const char* gains, const Metrics& m) {
    const bool settled = std::all_of(m.settled.begin(), m.settled.end(), [](bool b) { return b; });
    c << variant << "," << gains << "," << csv_number(m.itae) << "," << csv_number(m.iae) << ","
      << csv_number(m.settling_time.maxCoeff()) << "," << (settled ? 1 : 0) << ","
      << csv_number(m.saturated_time.sum()) << "," << csv_number(m.energy) << ","
      << (m.diverged ? 1 : 0) << "\n";
  };
  for (const RobustnessRow& r : s.robustness) {
    for (int g = 0; g < kGainSets; ++g) row(r.variant, kGainSetKey[g], r.metrics[g]);
    if (r.has_robust_tuned) row(r.variant, kRobustTunedKey, r.robust_tuned);
  }
  return c.str();
}

// ---- results.json ------------------------------------------------------------------------

using json::Json;

using tuner::gains_json;

Json metrics_json(const CaseRun& r, const JointVector& limit) {
  const Metrics& m = r.result.metrics;
  Json j;
  j["itae"] = m.itae;
  j["iae"] = m.iae;
  j["ise"] = m.ise;
  j["itse"] = m.itse;
  j["settling_time"] = json::array(m.settling_time);
  j["settled"] = m.settled;
  j["max_abs_error"] = json::array(m.max_abs_error);
  j["peak_torque_commanded"] = json::array(m.peak_torque_commanded);
  j["peak_torque_applied"] = json::array(m.peak_torque_applied);
  j["torque_limit"] = json::array(limit);
  j["saturated_time"] = json::array(m.saturated_time);
  j["torque_variation"] = json::array(r.torque_variation);
  j["torque_effort"] = json::array(r.torque_effort);
  j["energy"] = m.energy;
  j["error_free_time"] = r.error_free_time;
  j["max_error_after_2s"] = r.max_error_after_2s;
  j["diverged"] = m.diverged;
  return j;
}

Json tuning_json(const tuner::TuneSummary& t) {
  Json j;
  j["gains"] = gains_json(t.best_gains);
  j["cost"] = t.best_evaluation.cost;
  j["itae"] = t.best_evaluation.itae;
  j["penalty"] = t.best_evaluation.penalty;
  j["global_cost"] = t.global.best_f;
  j["global_fevals"] = t.global.fevals;
  j["refine_cost_before"] = t.refinement.cost_start;
  j["refine_cost_after"] = t.refinement.cost;
  j["refine_improved"] = t.refinement.improved;
  j["refine_simulations"] = t.refinement.simulations;
  j["ceres"] = t.refinement.brief_report;
  j["wall_seconds"] = t.wall_seconds;
  j["interrupted"] = t.global.interrupted;
  // Multi-start: every seed's global and refined J and gains, and the spread of the final J.
  Json runs = Json::array();
  for (const tuner::RestartRun& r : t.restarts) {
    Json o;
    o["seed"] = r.seed;
    o["global_cost"] = r.cost;
    o["global_x"] = r.x;
    o["refined"] = r.refined;
    o["cost"] = r.refined ? r.refined_cost : r.cost;
    o["x"] = r.refined ? r.refined_x : r.x;
    runs.push_back(std::move(o));
  }
  j["restarts"] = std::move(runs);
  j["winner_seed"] = t.winner < t.restarts.size() ? t.restarts[t.winner].seed : 0u;
  const RestartSpread sp = restart_spread(t);
  Json spread;
  spread["runs"] = sp.runs;
  spread["best"] = sp.best;
  spread["median"] = sp.median;
  spread["worst"] = sp.worst;
  j["spread"] = std::move(spread);
  return j;
}

// What the impulse and noise responses share: the joints (1-based, as in the report) and the
// time window [start, end] in s.
Json response_window(const std::vector<int>& joints, double start, double end) {
  Json one_based = Json::array();
  for (const int j : joints) one_based.push_back(j + 1);
  Json o;
  o["joints"] = std::move(one_based);
  o["start"] = start;
  o["end"] = end;
  return o;
}

Json noise_json(const NoiseResponse& n) {
  Json nr = response_window(n.joints, n.start, n.end);
  nr["noise_std"] = json::array(n.noise_std);
  nr["rms_deviation"] = json::array(n.rms_deviation);
  nr["rms_torque_change"] = json::array(n.rms_torque_change);
  return nr;
}

Json track_json(const Track& t) {
  const JointVector& limit = t.nominal.scenario.effort_limit;
  Json tr;
  tr["description"] = t.description;
  tr["torque_limit"] = json::array(limit);
  Json table2;
  table2["gains"] = gains_json(t.gain_values[kTable2]);
  table2["cost"] = t.table2_evaluation.cost;
  table2["itae"] = t.table2_evaluation.itae;
  table2["penalty"] = t.table2_evaluation.penalty;
  Json tuning;
  tuning["fopid"] = tuning_json(t.fopid_tune);
  tuning["iopid"] = tuning_json(t.iopid_tune);
  Json anti_windup;
  anti_windup["method"] = "back-calculation";
  anti_windup["tracking_time"] = kAntiWindupTrackingTime;
  for (int g = 0; g < kGainSets; ++g) {
    Json m;
    m["itae"] = t.anti_windup[g].itae;
    m["diverged"] = t.anti_windup[g].diverged;
    m["peak_torque_commanded"] = json::array(t.anti_windup[g].peak_torque_commanded);
    m["saturated_time"] = t.anti_windup[g].saturated_time.sum();
    anti_windup[kGainSetKey[g]] = std::move(m);
  }
  tr["anti_windup"] = std::move(anti_windup);
  tuning["table2"] = std::move(table2);
  tr["tuning"] = std::move(tuning);
  Json cases;
  for (std::size_t v = 0; v < 3; ++v) {
    Json per;
    for (int g = 0; g < kGainSets; ++g) per[kGainSetKey[g]] = metrics_json(t.cases[v][g], limit);
    cases[kCaseVariantKey[v]] = std::move(per);
  }
  tr["cases"] = std::move(cases);
  Json impulse, noise;
  for (int g = 0; g < kGainSets; ++g) {
    const ImpulseResponse& i = t.impulse_response[g];
    Json ir = response_window(i.joints, i.start, i.end);
    ir["peak_deviation"] = json::array(i.peak_deviation);
    ir["recovery_time"] = json::array(i.recovery_time);
    ir["recovered"] = i.recovered;
    impulse[kGainSetKey[g]] = std::move(ir);
    noise[kGainSetKey[g]] = noise_json(t.noise_response[g]);
  }
  tr["impulse_response"] = std::move(impulse);
  tr["noise_response"] = std::move(noise);
  if (!t.noise_other.key.empty()) {
    Json other;
    other["variant"] = t.noise_other.key;
    other["reference"] = t.noise_other_reference.key;
    other["description"] = t.noise_other.description;
    for (int g = 0; g < kGainSets; ++g)
      other[kGainSetKey[g]] = noise_json(t.noise_other_response[g]);
    tr["noise_response_other_velocity"] = std::move(other);
  }
  Json claims = Json::array();
  for (const Claim& c : t.claims) {
    Json o;
    o["section"] = c.section;
    o["claim"] = c.claim;
    o["paper"] = c.paper;
    o["measured"] = c.measured;
    o["verdict"] = c.verdict;
    o["rule"] = c.rule;
    claims.push_back(std::move(o));
  }
  tr["claims"] = std::move(claims);
  return tr;
}

bool all_settled(const Metrics& m) {
  return !m.diverged && std::all_of(m.settled.begin(), m.settled.end(), [](bool b) { return b; });
}

Json robustness_cell_json(const Metrics& m) {
  Json o;
  o["itae"] = m.itae;
  o["max_settling_time"] = m.settling_time.maxCoeff();
  o["settled"] = all_settled(m);
  o["saturated_time"] = m.saturated_time.sum();
  o["diverged"] = m.diverged;
  return o;
}

Json evaluation_json(const tuner::Evaluation& e, Json o = Json::object()) {
  o["cost"] = e.cost;
  o["itae"] = e.itae;
  o["penalty"] = e.penalty;
  o["excess"] = e.excess;
  o["settled"] = all_settled(e.metrics);
  o["diverged"] = e.diverged;
  return o;
}

// results.json `robust_tuning`: {"tuned": false} when the stage was skipped (interrupted).
Json robust_tuning_json(const Study& s) {
  const RobustTuning& rt = s.robust_tuning;
  Json j;
  j["tuned"] = rt.tuned;
  if (!rt.tuned) return j;
  const tuner::TuneSummary& t = rt.tune;
  j["task"] = s.tracks.back().key;
  j["scenario"] = "scenarios/" + rt.scenario.key + ".yaml";
  j["aggregate"] = to_string(t.robust.aggregate);
  std::vector<std::string> names;
  for (const PlantVariant& v : t.robust.variants) names.push_back(v.name);
  j["variants"] = names;
  j["gains"] = gains_json(t.best_gains);
  j["cost"] = t.best_evaluation.cost;  // the aggregate: the worst variant's J
  j["global_cost"] = t.global.best_f;
  j["global_fevals"] = t.global.fevals;
  j["refine_simulations"] = t.refinement.simulations;
  j["nominal_tuned_cost"] = rt.nominal_tuned.cost;  // the nominal-tuned FOPID, same objective
  Json per = Json::array();
  for (std::size_t k = 0; k < t.best_evaluation.variants.size(); ++k) {
    Json name;
    name["name"] = k < names.size() ? names[k] : std::string();
    Json o = evaluation_json(t.best_evaluation.variants[k], std::move(name));
    if (k < rt.nominal_tuned.variants.size())
      o["nominal_tuned"] = evaluation_json(rt.nominal_tuned.variants[k]);
    per.push_back(std::move(o));
  }
  j["per_variant"] = std::move(per);
  j["nominal_run"] = robustness_cell_json(rt.nominal_run);  // simulate() on the tracking variant
  j["wall_seconds"] = t.wall_seconds;  // the tuning (global stage and refinement)
  j["cpu_seconds"] = rt.cpu_seconds;   // the stage: the tuning and one evaluation, all threads
  j["interrupted"] = t.global.interrupted;
  return j;
}

}  // namespace

std::string results_json(const Study& s) {
  const Budget& b = s.options.budget;
  Json root;
  root["command"] = s.options.command_line;
  root["versions"] = versions_text();
  root["scenario"] = s.base.scenario.source.filename().string();
  root["dynamics"] = json::dynamics_record(*s.base.scenario.model);
  root["quick"] = s.options.quick;
  root["interrupted"] = s.interrupted;
  root["wall_seconds"] = s.wall_seconds;
  root["seed"] = s.options.seed;
  root["threads"] = tuner::resolve_threads(s.options.threads);
  Json budget;
  budget["population"] = b.population;
  budget["generations"] = b.generations;
  budget["refine_method"] = tuner::to_string(s.tracks.front().fopid_options.refinement.method);
  budget["restarts"] = b.restarts;
  budget["refine_evaluations"] = b.refine_evaluations;
  budget["sensitivity_population"] = b.sensitivity_population;
  budget["sensitivity_generations"] = b.sensitivity_generations;
  budget["sensitivity_refine_evaluations"] = b.sensitivity_refine_evaluations;
  budget["robust_population"] = b.robust_population;
  budget["robust_generations"] = b.robust_generations;
  budget["robust_refine_evaluations"] = b.robust_refine_evaluations;
  budget["compare_population"] = b.compare_population;
  budget["compare_generations"] = b.compare_generations;
  budget["compare_seeds"] = b.compare_seeds;
  root["budget"] = std::move(budget);
  Json feas;
  feas["feasible"] = s.feasibility.feasible;
  feas["peak_torque_required"] = json::array(s.feasibility.peak_torque);
  feas["peak_time"] = json::array(s.feasibility.peak_time);
  feas["torque_limit"] = json::array(s.feasibility.limit);
  feas["margin"] = json::array(s.feasibility.margin);
  root["feasibility"] = std::move(feas);
  Json tracks;
  for (const Track& t : s.tracks) tracks[t.key] = track_json(t);
  root["tracks"] = std::move(tracks);
  Json comparison;
  for (const tuner::Algorithm a : s.options.comparison) {
    const ComparisonStats st = comparison_stats(s, a);
    std::vector<double> finals;
    for (const ComparisonRun& r : s.comparison)
      if (r.algorithm == a) finals.push_back(r.summary.best_f);
    Json c;
    c["runs"] = st.runs;
    c["fevals_per_run"] = st.fevals;
    c["median_simulated_per_run"] = st.median_simulated;
    c["final_cost"] = finals;
    c["median_final_cost"] = st.median_final;
    c["min_final_cost"] = st.min_final;
    c["max_final_cost"] = st.max_final;
    c["median_wall_seconds"] = st.median_wall;
    c["median_cpu_seconds"] = st.median_cpu;
    if (!s.options.serial_comparison) c["median_algorithm_cpu_seconds"] = st.median_own_cpu;
    const ComparisonStats ga = comparison_stats(s, tuner::Algorithm::kSga);
    if (ga.runs > 0) {
      const double e = median_evaluations_to(s, a, ga.median_final);
      const double t = median_time_to(s, a, ga.median_final);
      c["target_cost"] = ga.median_final;  // GA's median final J
      // Absent when at least half the runs never reached it (the report's "never").
      if (std::isfinite(e)) c["median_evaluations_to_target"] = e;
      if (std::isfinite(t)) c["median_cpu_seconds_to_target"] = t;
    }
    comparison[tuner::to_string(a)] = std::move(c);
  }
  root["comparison"] = std::move(comparison);
  Json timing;
  timing["runs"] = s.options.serial_comparison ? "one at a time" : "side by side";
  timing["wall_seconds"] = s.comparison_wall;
  if (!s.options.serial_comparison) {
    timing["batches"] = s.comparison_rounds;
    timing["candidates"] = s.comparison_candidates;
    timing["simulated"] = s.comparison_simulated;
  }
  root["comparison_timing"] = std::move(timing);
  Json sensitivity = Json::array();
  for (const SensitivityRow& row : s.sensitivity) {
    Json o;
    o["penalty_weight"] = row.weight;
    o["gains"] = gains_json(row.tune.best_gains);
    o["cost"] = row.tune.best_evaluation.cost;
    o["itae"] = row.tune.best_evaluation.itae;
    o["excess"] = row.tune.best_evaluation.excess;
    o["penalty"] = row.tune.best_evaluation.penalty;
    o["fevals"] = row.tune.global.fevals;
    o["refine_simulations"] = row.tune.refinement.simulations;
    sensitivity.push_back(std::move(o));
  }
  root["penalty_sensitivity"] = std::move(sensitivity);
  Json robust;
  for (const RobustnessRow& r : s.robustness) {
    Json per;
    for (int g = 0; g < kGainSets; ++g) per[kGainSetKey[g]] = robustness_cell_json(r.metrics[g]);
    if (r.has_robust_tuned) per[kRobustTunedKey] = robustness_cell_json(r.robust_tuned);
    robust[r.variant] = std::move(per);
  }
  root["robustness"] = std::move(robust);
  root["robust_tuning"] = robust_tuning_json(s);
  return json::dump(root);
}

// ---- report.md ---------------------------------------------------------------------------

namespace {

std::vector<std::string> gain_cells(const std::array<double, 5>& g) {
  return {sig(g[0], 5), sig(g[1], 5), sig(g[2], 5), sig(g[3], 4), sig(g[4], 4)};
}

std::string figure(const std::string& file, const std::string& caption) {
  return "![" + caption + "](figures/" + file + ".png)\n\n*" + caption + "* (`figures/" + file +
         ".svg`, data in `data/`)\n\n";
}

std::string per_joint_table(const Track& t, std::size_t v) {
  const int n = t.nominal.scenario.dof();
  std::vector<std::string> header{"quantity", "gains"};
  for (int j = 0; j < n; ++j) header.push_back(joint_label(j));
  std::vector<std::vector<std::string>> rows;
  auto add = [&](const std::string& what, auto value) {
    for (int g = 0; g < kGainSets; ++g) {
      std::vector<std::string> r{what, kGainSetLabel[g]};
      for (int j = 0; j < n; ++j) r.push_back(value(t.cases[v][g], j));
      rows.push_back(r);
    }
  };
  add("settling time [s]", [](const CaseRun& c, int j) {
    return fixed(c.result.metrics.settling_time(j), 2) + (c.result.metrics.settled[j] ? "" : "*");
  });
  add("max \\|e\\| [rad]",
      [](const CaseRun& c, int j) { return sig(c.result.metrics.max_abs_error(j), 3); });
  add("peak τ applied [N·m]",
      [](const CaseRun& c, int j) { return fixed(c.result.metrics.peak_torque_applied(j), 1); });
  add("peak τ commanded [N·m]",
      [](const CaseRun& c, int j) { return fixed(c.result.metrics.peak_torque_commanded(j), 1); });
  add("saturated [s]",
      [](const CaseRun& c, int j) { return fixed(c.result.metrics.saturated_time(j), 3); });
  add("Σ\\|Δτ\\| [N·m]", [](const CaseRun& c, int j) { return sig(c.torque_variation(j), 4); });
  std::string limits = "Torque limits (eq. 23):";
  for (int j = 0; j < n; ++j)
    limits += cat(" ", joint_label(j), " ", fixed(t.nominal.scenario.effort_limit(j), 0));
  return table(header, rows) + "\n" + limits +
         " N·m. `*`: not settled by the end of the run (the time shown is the end).\n";
}

std::string totals_table(const Track& t, std::size_t v) {
  std::vector<std::vector<std::string>> rows;
  for (int g = 0; g < kGainSets; ++g) {
    const CaseRun& c = t.cases[v][g];
    const Metrics& m = c.result.metrics;
    rows.push_back({kGainSetLabel[g], sig(m.itae, 5), sig(m.iae, 4), sig(m.ise, 4),
                    fixed(m.settling_time.maxCoeff(), 2), fixed(c.error_free_time, 2),
                    fixed(m.saturated_time.sum(), 3), sig(m.energy, 5), m.diverged ? "yes" : "no"});
  }
  return table({"gains", "ITAE [rad·s²]", "IAE [rad·s]", "ISE [rad²·s]", "settling, slowest [s]",
                "\\|e\\| ≤ 1e-3 rad from [s]", "saturated, Σ joints [s]", "energy [J]", "diverged"},
               rows);
}

void track_sections(std::ostream& r, const Study& s, const Track& tr) {
  const Scenario& base = s.base.scenario;
  r << "### Tuned gains\n\n";
  {
    std::vector<std::vector<std::string>> rows;
    const std::array<const tuner::TuneSummary*, 2> tunes{&tr.fopid_tune, &tr.iopid_tune};
    for (int g = 0; g < kGainSets; ++g) {
      std::vector<std::string> row{kGainSetLabel[g]};
      for (const std::string& c : gain_cells(tr.gain_values[g])) row.push_back(c);
      if (g < 2) {
        const tuner::TuneSummary& tune = *tunes[g];
        row.push_back(sig(tune.best_evaluation.cost, 5));
        row.push_back(sig(tune.best_evaluation.itae, 5));
        row.push_back(sig(tune.global.best_f, 5) + " → " + sig(tune.refinement.cost, 5));
        row.push_back(std::to_string(tune.global.fevals) + " + " +
                      std::to_string(tune.refinement.simulations));
        row.push_back(fixed(tune.wall_seconds, 1));
      } else {
        row.push_back(sig(tr.table2_evaluation.cost, 5));
        row.push_back(sig(tr.table2_evaluation.itae, 5));
        row.insert(row.end(), {"–", "–", "–"});
      }
      rows.push_back(row);
    }
    r << table({"gains", "kp", "ki", "kd", "λ", "μ", "J", "ITAE", "J: GWO → refined",
                "evaluations (GWO + refinement)", "wall [s]"},
               rows)
      << "\nJ and ITAE on the tracking task; IOPID is the same tuner with λ = μ = 1 fixed. "
         "Per-iteration history: `data/tuning_history.csv`; the tuner's own files: "
         "`tuning/"
      << tr.key << "-fopid/`, `tuning/" << tr.key << "-iopid/`.\n\n";
    // The search box shapes the result where the optimum sits on it (issue of the box's limits).
    const auto on_bounds = [](const tuner::TuneSummary& t) {
      std::string text;
      for (const auto& [k, upper] : tuner::active_bounds(t.best_x, t.lower, t.upper))
        text += (text.empty() ? "" : ", ") + std::string(TuningBounds::kNames[k]) + " at its " +
                (upper ? "upper" : "lower") + " bound " + sig(upper ? t.upper[k] : t.lower[k], 4);
      return text.empty() ? std::string("none") : text;
    };
    r << "On a bound of the search box (within " << sig(tuner::kActiveBoundTolerance, 2)
      << " of its width): FOPID " << on_bounds(tr.fopid_tune) << "; IOPID "
      << on_bounds(tr.iopid_tune) << ".\n\n";
  }
  {  // Multi-start: the landscape of the FOPID is rugged, one seed must not decide a verdict.
    std::vector<std::vector<std::string>> rows;
    const std::array<const tuner::TuneSummary*, 2> tunes{&tr.fopid_tune, &tr.iopid_tune};
    for (int g = 0; g < 2; ++g) {
      const tuner::TuneSummary& tune = *tunes[g];
      for (std::size_t k = 0; k < tune.restarts.size(); ++k) {
        const tuner::RestartRun& run = tune.restarts[k];
        const pagmo::vector_double& x = run.refined ? run.refined_x : run.x;
        std::array<double, 5> gains{x[0], x[1], x[2], 1.0, 1.0};
        if (x.size() == 5) gains = {x[0], x[1], x[2], x[3], x[4]};
        std::vector<std::string> row{
            kGainSetLabel[g], std::to_string(run.seed) + (k == tune.winner ? " (kept)" : "")};
        row.push_back(sig(run.cost, 5));
        row.push_back(run.refined ? sig(run.refined_cost, 5) : "–");
        for (const std::string& c : gain_cells(gains)) row.push_back(c);
        rows.push_back(row);
      }
    }
    const RestartSpread f = restart_spread(tr.fopid_tune), i = restart_spread(tr.iopid_tune);
    r << "Multi-start: each controller tuned from " << f.runs
      << " seeds (the same budget each), the best refined J kept; the claims compare the best "
         "of each. FOPID J best / median / worst "
      << sig(f.best, 5) << " / " << sig(f.median, 5) << " / " << sig(f.worst, 5) << "; IOPID "
      << sig(i.best, 5) << " / " << sig(i.median, 5) << " / " << sig(i.worst, 5) << ".\n\n"
      << table({"gains", "seed", "J, GWO", "J, refined", "kp", "ki", "kd", "λ", "μ"}, rows) << "\n";
  }

  r << "### Tracking from the offset initial state (Figs. 5–7)\n\n"
    << totals_table(tr, 0) << "\n"
    << per_joint_table(tr, 0) << "\n"
    << figure(prefixed(tr, "fig05_tracking"), "Fig. 5: joint positions vs the reference")
    << figure(prefixed(tr, "fig06_errors"), "Fig. 6: tracking errors")
    << figure(prefixed(tr, "fig07_torques"), "Fig. 7: applied torques, limits dashed");

  r << "### Anti-windup (beyond the paper)\n\nThe paper's controller has none: the integral "
       "keeps integrating while a torque is clamped. The same gains (tuned without it) on the "
       "tracking run with back-calculation on the integrator's input, T_t = "
    << sig(kAntiWindupTrackingTime, 3) << " s (docs/simulator.md, \"Anti-windup\"):\n\n";
  {
    std::vector<std::vector<std::string>> rows;
    for (int g = 0; g < kGainSets; ++g) {
      const Metrics& none = tr.cases[0][g].result.metrics;
      const Metrics& aw = tr.anti_windup[g];
      const auto peak = [](const Metrics& m) { return m.peak_torque_commanded.maxCoeff(); };
      rows.push_back({kGainSetLabel[g], none.diverged ? "diverged" : sig(none.itae, 4),
                      aw.diverged ? "diverged" : sig(aw.itae, 4), sig(peak(none), 4),
                      sig(peak(aw), 4), fixed(none.saturated_time.sum(), 3),
                      fixed(aw.saturated_time.sum(), 3)});
    }
    r << table({"gains", "ITAE, none", "ITAE, back-calculation", "peak \\|τ_cmd\\| [N·m], none",
                "peak \\|τ_cmd\\|, back-calculation", "saturated Σ [s], none",
                "saturated Σ [s], back-calculation"},
               rows)
      << "\n";
  }

  r << "### Impulse disturbance at t = "
    << (base.disturbances.empty() ? std::string("–") : sig(base.disturbances.front().start, 3))
    << " s (Figs. 8–9)\n\n"
    << totals_table(tr, 1) << "\n";
  {
    std::vector<std::vector<std::string>> rows;
    for (int g = 0; g < kGainSets; ++g) {
      const ImpulseResponse& i = tr.impulse_response[g];
      for (const int j : i.joints)
        rows.push_back({kGainSetLabel[g], joint_label(j), sig(i.peak_deviation(j), 3),
                        i.recovered[j] ? fixed(i.recovery_time(j), 3) : "not recovered"});
    }
    r << "Deviation caused by the impulse (Δe = e with impulse − e without, same gains):\n\n"
      << table({"gains", "joint", "peak \\|Δe\\| [rad]", "back within 10 % of the peak after [s]"},
               rows)
      << "\n"
      << figure(prefixed(tr, "fig08_disturbance"),
                "Fig. 8: applied torque and the external disturbance")
      << figure(prefixed(tr, "fig09_disturbance_error"), "Fig. 9: errors with the impulse");
  }
  r << "### Sensor noise (Figs. 10–11)\n\n" << totals_table(tr, 2) << "\n";
  {
    std::vector<std::vector<std::string>> rows;
    for (int g = 0; g < kGainSets; ++g) {
      const NoiseResponse& nr = tr.noise_response[g];
      for (const int j : nr.joints)
        rows.push_back({kGainSetLabel[g], joint_label(j), sig(nr.noise_std(j), 3),
                        sig(nr.rms_deviation(j), 3),
                        sig(nr.rms_deviation(j) / std::max(nr.noise_std(j), 1e-300), 3),
                        sig(nr.rms_torque_change(j), 3)});
    }
    r << "Inside the noise window, against the noise-free run with the same gains:\n\n"
      << table({"gains", "joint", "noise σ [rad]", "RMS Δq true [rad]", "ratio", "RMS Δτ [N·m]"},
               rows)
      << "\n";
    if (!tr.noise_other.key.empty()) {
      std::vector<std::vector<std::string>> other;
      for (int g = 0; g < kGainSets; ++g) {
        const NoiseResponse& nr = tr.noise_other_response[g];
        for (const int j : nr.joints)
          other.push_back({kGainSetLabel[g], joint_label(j), sig(nr.noise_std(j), 3),
                           sig(nr.rms_deviation(j), 3),
                           sig(nr.rms_deviation(j) / std::max(nr.noise_std(j), 1e-300), 3),
                           sig(nr.rms_torque_change(j), 3)});
      }
      r << "The other sensor model (`scenarios/" << tr.noise_other.key
        << ".yaml`): " << tr.noise_other.description
        << ", against the same measurement without noise (σ = 0, `scenarios/"
        << tr.noise_other_reference.key << ".yaml`), so the filter's own lag is not counted:\n\n"
        << table({"gains", "joint", "noise σ [rad]", "RMS Δq true [rad]", "ratio", "RMS Δτ [N·m]"},
                 other)
        << "\n";
    }
    r << figure(prefixed(tr, "fig10_noise_measurement"),
                "Fig. 10: measured vs true position of joint 1")
      << figure(prefixed(tr, "fig11_noise_error"),
                "Fig. 11: error and torque of joint 1 with sensor noise");
  }
}

// The paper's robot (models/fanuc_m710ic70.urdf): the prose about its provenance applies.
bool is_paper_robot(const Scenario& sc) {
  return sc.model_path.filename() == "fanuc_m710ic70.urdf";
}

// The cost as the tuner's options define it (tuner/problem.hpp).
std::string cost_text(const tuner::ProblemOptions& p) {
  const std::string w = sig(p.penalty_weight, 4);
  switch (p.penalty) {
    case tuner::Penalty::kExcess:
      return "J = ITAE (eq. 22) + " + w +
             " · Σ_i ∫ max(0, |τ_cmd,i| − L_i)/L_i dt (torque beyond the limit, docs/tuner.md)";
    case tuner::Penalty::kSaturatedTime:
      return "J = ITAE (eq. 22) + " + w + " · Σ_i (time with |τ_cmd,i| > L_i)";
    case tuner::Penalty::kDeath:
      return "J = ITAE (eq. 22), or " + sig(p.death_cost, 4) + " when any joint saturates";
    case tuner::Penalty::kNone:
      return "J = ITAE (eq. 22), no torque penalty";
  }
  return "J = ITAE (eq. 22)";
}

std::string operators_text(const OperatorOptions& o) {
  std::string t = o.definition == Definition::kCaputo ? "Caputo" : "Riemann–Liouville";
  t += o.derivative_input == DerivativeInput::kVelocity
           ? ", D^μ e = I^(1−μ) ė from the measured velocity"
           : ", D^μ e from the error signal";
  t += ", method `" + std::string(to_string(o.method)) + "`";
  if (o.method == Method::kSoe) t += " (sum-of-exponentials memory, ε = " + sig(o.epsilon, 3) + ")";
  return t;
}

std::string friction_text(const FrictionOptions& f) {
  if (!f.plant && !f.compensate) return "friction off (plant and controller)";
  std::string t = f.plant ? "the plant has the model's friction" : "the plant has no friction";
  t += f.compensate ? ", the controller compensates it" : ", the controller does not compensate it";
  return t + " (sign smoothed over " + sig(f.velocity_scale, 3) + " rad/s)";
}

// Section 6's robust tuning: the setup, the two FOPIDs' gains and worst J, per plant their J,
// ITAE and settling (the tuner's evaluations, the same objective for both), and a sentence from
// the robustness runs' numbers.
void robust_tuning_section(std::ostream& r, const Study& s) {
  const RobustTuning& rt = s.robust_tuning;
  const Budget& b = s.options.budget;
  r << "### Robust tuning (beyond the paper)\n\n";
  if (!rt.tuned) {
    r << "Not run (interrupted).\n\n";
    return;
  }
  const tuner::TuneSummary& t = rt.tune;
  const Track& track = s.tracks.back();
  std::string plants = "the nominal plant";
  for (const std::string& p : rt.plants) plants += ", " + p;
  r << "The FOPID tuned again on the " << track.key
    << " task's tracking variant for the **worst** J over " << t.robust.variants.size()
    << " plants (" << plants << "; the plant variants of the table above, the controller keeps "
    << "the nominal model), `robust: {aggregate: " << to_string(t.robust.aggregate)
    << "}` in `scenarios/" << rt.scenario.key << ".yaml`: GWO " << b.robust_population
    << " wolves × " << b.robust_generations << " iterations, seed " << s.options.seed
    << ", then at most " << b.robust_refine_evaluations << " refinement simulations; "
    << fixed(t.wall_seconds, 1) << " s wall, " << fixed(rt.cpu_seconds, 1) << " s CPU for the stage"
    << (t.global.interrupted ? " (**interrupted**)" : "")
    << ". J = ITAE + penalty as in the tuning above; the nominal-tuned FOPID is evaluated on "
       "the same objective.\n\n";
  std::vector<std::vector<std::string>> gains;
  const auto gains_row = [](const char* label, const std::array<double, 5>& g, double worst) {
    std::vector<std::string> row{label};
    for (const std::string& c : gain_cells(g)) row.push_back(c);
    row.push_back(sig(worst, 5));
    return row;
  };
  gains.push_back(
      gains_row("FOPID (tuned, nominal)", track.gain_values[kFopid], rt.nominal_tuned.cost));
  gains.push_back(gains_row("FOPID (robust-tuned)", t.best_gains, t.best_evaluation.cost));
  r << table({"gains", "kp", "ki", "kd", "λ", "μ", "worst J"}, gains) << "\n";
  std::vector<std::vector<std::string>> rows;
  const auto yes_no = [](const tuner::Evaluation& e) {
    return e.diverged ? std::string("diverged") : all_settled(e.metrics) ? "yes" : "no";
  };
  for (std::size_t k = 0; k < t.best_evaluation.variants.size(); ++k) {
    const tuner::Evaluation& robust = t.best_evaluation.variants[k];
    const tuner::Evaluation& nominal = rt.nominal_tuned.variants.at(k);
    rows.push_back({t.robust.variants.at(k).name, sig(nominal.cost, 5), sig(robust.cost, 5),
                    sig(nominal.itae, 5), sig(robust.itae, 5), yes_no(nominal), yes_no(robust)});
  }
  r << table({"plant", "J nominal-tuned", "J robust-tuned", "ITAE nominal-tuned",
              "ITAE robust-tuned", "settled nominal-tuned", "settled robust-tuned"},
             rows)
    << "\n";
  // The sentence, from the table's values: the worst J (a diverged run costs the divergence
  // penalty, so it counts), where the FOPIDs diverge, how many plants they settle on, the worst
  // ITAE of the runs that did not diverge, and the nominal plant's ITAE (the price).
  struct Summary {
    double worst_j = -1.0, worst_itae = -1.0;
    std::string worst_j_plant, worst_itae_plant, diverged;
    int settled = 0;
  };
  const auto summarise = [&t](const tuner::Evaluation& e) {
    Summary out;
    for (std::size_t k = 0; k < e.variants.size(); ++k) {
      const tuner::Evaluation& v = e.variants[k];
      const std::string& plant = t.robust.variants.at(k).name;
      if (v.cost > out.worst_j) {
        out.worst_j = v.cost;
        out.worst_j_plant = plant;
      }
      if (v.diverged) {
        out.diverged += (out.diverged.empty() ? "" : ", ") + plant;
      } else if (v.itae > out.worst_itae) {
        out.worst_itae = v.itae;
        out.worst_itae_plant = plant;
      }
      out.settled += all_settled(v.metrics) ? 1 : 0;
    }
    return out;
  };
  const Summary nominal = summarise(rt.nominal_tuned), robust = summarise(t.best_evaluation);
  const std::size_t count = t.best_evaluation.variants.size();
  const auto change = [](double from, double to) {  // 10 times or more as a ratio
    const double c = to / from - 1.0;
    if (to >= 10.0 * from) return cat(sig(to / from, 3), " times as high");
    return cat(fixed(100.0 * std::abs(c), 1), " % ", c <= 0.0 ? "lower" : "higher");
  };
  const auto behaviour = [count](const Summary& x) {
    return cat("diverges on ", x.diverged.empty() ? std::string("none") : x.diverged,
               " and settles on ", std::to_string(x.settled), " of ", std::to_string(count));
  };
  const auto worst_itae = [](const Summary& x) {
    return x.worst_itae < 0.0 ? std::string("none (every run diverged)")
                              : cat(sig(x.worst_itae, 4), " (", x.worst_itae_plant, ")");
  };
  const tuner::Evaluation& nominal_a = rt.nominal_tuned.variants.at(0);
  const tuner::Evaluation& nominal_b = t.best_evaluation.variants.at(0);
  r << "Measured (the table above): over these " << count << " plants the worst J is "
    << sig(nominal.worst_j, 5) << " (" << nominal.worst_j_plant
    << ") for the nominal-tuned FOPID and " << sig(robust.worst_j, 5) << " ("
    << robust.worst_j_plant << ") robust-tuned, " << change(nominal.worst_j, robust.worst_j)
    << "; the nominal-tuned one " << behaviour(nominal) << ", the robust-tuned one "
    << behaviour(robust) << "; the worst ITAE of the runs that did not diverge is "
    << worst_itae(nominal) << " against " << worst_itae(robust) << "; on the "
    << t.robust.variants.at(0).name << " plant the robust-tuned ITAE is " << sig(nominal_b.itae, 4)
    << " against " << sig(nominal_a.itae, 4) << ", " << change(nominal_a.itae, nominal_b.itae)
    << ".\n\n";
}

}  // namespace

std::string report_markdown(const Study& s) {
  const Scenario& base = s.base.scenario;
  const Budget& b = s.options.budget;
  const int n = base.dof();
  std::ostringstream r;
  r << "# Rezali et al. (2023), section 4, reproduced\n\n"
    << "FOPID computed-torque control of the " << base.model->info().source
    << " model, tuned by GWO under the torque limits of eq. (23), against an IOPID tuned the "
       "same way and the paper's Table 2 gains.\n\n"
    << "- Command: `" << s.options.command_line << "`\n"
    << "- Scenario: `" << base.source.filename().string() << "` (variants as run in `scenarios/`)\n"
    << "- " << dynamics_record_line(*base.model) << "\n"
    << "- Budget"
    << (s.options.quick ? " (**--quick**: a reduced budget, for tests; the numbers "
                          "are not the study's)"
                        : "")
    << ": tuning from " << b.restarts << " seeds (" << s.options.seed << "–"
    << s.options.seed + b.restarts - 1 << "), each GWO " << b.population << " wolves × "
    << b.generations << " iterations then "
    << tuner::to_string(s.tracks.front().fopid_options.refinement.method) << " (at most "
    << b.refine_evaluations << " simulations), the best kept; optimiser comparison "
    << b.compare_population << " × (" << b.compare_generations
    << " + 1) evaluations per run, seeds 1–" << b.compare_seeds << "\n"
    << "- Threads: " << tuner::resolve_threads(s.options.threads) << "; wall time "
    << fixed(s.wall_seconds, 1) << " s"
    << (s.interrupted ? " (**interrupted**: the stages "
                        "stopped early; best so far)"
                      : "")
    << "\n- Versions: " << versions_text() << "\n\n";

  r << "## Choices where the paper is silent\n\n"
    << "- Initial state: q(0) = q_init + " << sig(base.initial_offset(0), 3)
    << " rad on every joint (the paper shows an offset but gives no value); q̇(0) = 0.\n"
    << "- Tuning is done on the tracking task alone (no disturbance, no noise); the impulse "
       "and the noise are then applied to the tuned controllers one at a time, and their effect "
       "is measured as the difference from the undisturbed run with the same gains.\n"
    << "- Cost: " << cost_text(s.tracks.front().fopid_options.problem)
    << "; the plant always receives the clamped torque.\n"
    << "- Fractional operators: " << operators_text(base.operators) << ", h = "
    << sig(base.control_period * 1e3, 3) << " ms, RK4.\n"
    << "- The impulse: " << (base.disturbances.empty() ? std::string("none") : [&] {
         const TorqueDisturbance& d = base.disturbances.front();
         std::string t = "a pulse of " + sig(d.width * 1e3, 3) + " ms at " + sig(d.start, 3) + " s of";
         for (int j = 0; j < n; ++j)
           if (d.torque(j) != 0) t += cat(" ", joint_label(j), " ", sig(d.torque(j), 4), " N·m");
         return t;
       }())
    << ". The noise: " << (base.noise.empty() ? std::string("none") : [&] {
         const SensorNoise& ns = base.noise.front();
         std::string t = "Gaussian, on";
         for (const int j : ns.joints) t += cat(" ", joint_label(j), " σ = ", sig(ns.std_dev(j), 3), " rad");
         t += ", " + sig(ns.start, 3) + "–" + sig(ns.end, 3) + " s";
         if (ns.cutoff_hz > 0) t += ", band-limited to " + sig(ns.cutoff_hz, 3) + " Hz";
         return t + ", on the measured positions; " +
                (ns.velocity == VelocityMeasurement::kClean
                     ? std::string("velocities are measured clean")
                     : "velocities differentiated from the noisy positions, filtered at " +
                           sig(velocity_cutoff(ns, base.control_period), 3) + " Hz");
       }())
    << ".\n"
    << "- Anti-windup: "
    << (base.anti_windup.method == AntiWindupMethod::kNone
            ? std::string("none, as in the paper (the integral keeps integrating while a torque "
                          "is clamped)")
            : std::string(to_string(base.anti_windup.method)) +
                  (base.anti_windup.method == AntiWindupMethod::kBackCalculation
                       ? ", tracking time " + sig(base.anti_windup.tracking_time, 3) + " s"
                       : std::string()))
    << ".\n"
    << "- Settling time: the earliest time after which |e_i| stays within max(2 % of the joint's "
       "travel, 1e-3 rad) until the end.\n"
    << "- Model: "
    << (is_paper_robot(base) ? "the ARTE inertial set of the M-710iC/50 on the M-710iC/70 "
                               "geometry (the only public set; models/README.md)"
                             : "`" + base.model_path.filename().string() + "`")
    << "; " << friction_text(base.friction) << ".\n\n";

  r << "## 1. Feasibility of the reference\n\n"
    << "Torque the reference needs, M q̈_d + C q̇_d + G (plant model), against the limits:\n\n";
  {
    std::vector<std::vector<std::string>> rows;
    for (int j = 0; j < n; ++j)
      rows.push_back({joint_label(j), fixed(s.feasibility.peak_torque(j), 1),
                      fixed(s.feasibility.peak_time(j), 2), fixed(s.feasibility.limit(j), 0),
                      fixed(s.feasibility.margin(j), 1) +
                          (s.feasibility.margin(j) < 0 ? " (infeasible)" : "")});
    r << table({"joint", "peak required [N·m]", "at [s]", "limit [N·m]", "margin [N·m]"}, rows)
      << "\n"
      << (s.feasibility.feasible
              ? "The reference is feasible under the limits.\n\n"
              : "**The reference is not feasible under the limits**: no controller can follow it "
                "exactly; every controller saturates near the end of the motion, and the tuner "
                "trades tracking error against torque beyond the limits.\n\n")
      << figure("feasibility", "Peak torque required by the reference vs the limits");
  }

  for (std::size_t k = 0; k < s.tracks.size(); ++k) {
    const Track& track = s.tracks[k];
    r << "## " << k + 2 << ". " << (track.key == "paper" ? "The paper's task" : "The feasible task")
      << ": " << track.description << "\n\n";
    track_sections(r, s, track);
  }
  const std::size_t next = s.tracks.size() + 2;
  r << "## " << next << ". GWO against GA and other optimisers (Fig. 12), on the paper's task\n\n";
  {
    const ComparisonStats ga = comparison_stats(s, tuner::Algorithm::kSga);
    const double target = ga.runs > 0 ? ga.median_final : std::numeric_limits<double>::quiet_NaN();
    std::vector<std::vector<std::string>> rows;
    for (const tuner::Algorithm a : s.options.comparison) {
      const ComparisonStats st = comparison_stats(s, a);
      if (st.runs == 0) continue;
      const double evals = median_evaluations_to(s, a, target);
      rows.push_back({tuner::to_string(a), std::to_string(st.runs), std::to_string(st.fevals),
                      sig(st.median_simulated, 5), sig(st.median_final, 5), sig(st.min_final, 5),
                      sig(st.max_final, 5), fixed(st.median_cpu, 2),
                      std::isfinite(evals) ? sig(evals, 5) : "never",
                      std::isfinite(evals) ? fixed(median_time_to(s, a, target), 2) : "never"});
      if (!s.options.serial_comparison)
        rows.back().insert(rows.back().begin() + 8, fixed(st.median_own_cpu, 3));
    }
    r << "The FOPID tuning problem, the same evaluation budget for every algorithm, seeds 1–"
      << b.compare_seeds << ". ";
    if (s.options.serial_comparison) {
      r << "The runs go one at a time, each with its own copy of the problem (no operator "
           "cache shared between runs), timed by the process's CPU time over the run (all the "
           "threads of its batched evaluations: GWO and PSO evaluate a generation in batches, "
           "sga, de and cmaes one candidate at a time inside pagmo). ";
    } else {
      r << "Every run goes side by side with the others, each with its own copy of the problem "
           "(no operator cache shared between runs): what the runs ask to have evaluated (a "
           "generation for GWO and PSO, one candidate for sga, de and cmaes, which evaluate one "
           "at a time inside pagmo) is simulated together, "
        << s.comparison_candidates << " candidates in " << s.comparison_rounds << " batches ("
        << s.comparison_simulated
        << " of them simulated), so every algorithm gets the same batched simulation. A run's "
           "CPU time is "
           "its own thread (the algorithm) plus its share of each batch's CPU time, by its "
           "candidates; the stage took "
        << fixed(s.comparison_wall, 1) << " s wall. ";
    }
    r << "A run answers a candidate it has evaluated before from its own evaluation cache, "
         "with the bits a simulation gives, without simulating it again (\"of them "
         "simulated\", median per run): the same rule for every algorithm; pagmo's sga "
         "evaluates every individual of each generation, also those crossover and mutation "
         "left unchanged. Target: "
      << (std::isfinite(target) ? "GA's median final J, " + sig(target, 5) : std::string("none"))
      << " (median over seeds of the evaluations and CPU time at which a run first reached it; "
         "\"never\" when at least half the runs did not):\n\n"
      << table(s.options.serial_comparison
                   ? std::vector<std::string>{"algorithm", "seeds", "evaluations per run",
                                              "of them simulated", "median final J", "best",
                                              "worst", "median CPU [s]", "evaluations to target",
                                              "CPU to target [s]"}
                   : std::vector<std::string>{"algorithm", "seeds", "evaluations per run",
                                              "of them simulated", "median final J", "best",
                                              "worst", "median CPU [s]", "of it the algorithm [s]",
                                              "evaluations to target", "CPU to target [s]"},
               rows)
      << "\n"
      << figure("fig12_optimisers",
                "Fig. 12: best J against evaluations and CPU time, median and range over seeds");
  }

  r << "## " << next + 1
    << ". Penalty-weight sensitivity (beyond the paper)\n\nThe FOPID on the paper's task "
       "tuned again with penalty weights w = 1, 10, 100 (the study uses "
    << sig(s.tracks.front().fopid_options.problem.penalty_weight, 3) << "), a smaller budget: GWO "
    << b.sensitivity_population << " wolves × " << b.sensitivity_generations << " iterations, seed "
    << s.options.seed << ", then at most " << b.sensitivity_refine_evaluations
    << " refinement simulations. J = ITAE + w · excess; excess = Σ_i ∫ max(0, |τ_cmd,i| − "
       "L_i)/L_i dt [s]:\n\n";
  {
    std::vector<std::vector<std::string>> rows;
    for (const SensitivityRow& row : s.sensitivity) {
      std::vector<std::string> cells{sig(row.weight, 3)};
      for (const std::string& c : gain_cells(row.tune.best_gains)) cells.push_back(c);
      cells.push_back(sig(row.tune.best_evaluation.cost, 5));
      cells.push_back(sig(row.tune.best_evaluation.itae, 5));
      cells.push_back(sig(row.tune.best_evaluation.excess, 4));
      rows.push_back(cells);
    }
    r << (rows.empty() ? std::string("Not run (interrupted).\n")
                       : table({"w", "kp", "ki", "kd", "λ", "μ", "J", "ITAE", "excess [s]"}, rows))
      << "\n";
  }

  r << "## " << next + 2 << ". Robustness beyond the paper\n\nThe gains tuned on the "
    << s.tracks.back().key
    << " task, on its tracking variant with a different plant (the controller keeps the "
       "nominal model) or operator method"
    << (s.robust_tuning.tuned ? ", and the FOPID robust-tuned over the plant variants (below)" : "")
    << ":\n\n";
  {
    const RobustTuning& rt = s.robust_tuning;
    const auto cell = [](const Metrics& m) {
      return m.diverged ? std::string("diverged")
                        : sig(m.itae, 4) + " / " + fixed(m.settling_time.maxCoeff(), 2) + " s";
    };
    std::vector<std::vector<std::string>> rows;
    for (std::size_t v = 0; v < s.robustness.size(); ++v) {
      std::vector<std::string> row{s.robustness_variants[v].key,
                                   s.robustness_variants[v].description};
      for (int g = 0; g < kGainSets; ++g) row.push_back(cell(s.robustness[v].metrics[g]));
      if (s.robustness[v].has_robust_tuned) row.push_back(cell(s.robustness[v].robust_tuned));
      rows.push_back(row);
    }
    std::vector<std::string> nominal_row{"nominal", "the tracking run above"};
    for (int g = 0; g < kGainSets; ++g)
      nominal_row.push_back(cell(s.tracks.back().cases[0][g].result.metrics));
    if (rt.tuned) nominal_row.push_back(cell(rt.nominal_run));
    rows.insert(rows.begin(), nominal_row);
    std::vector<std::string> header{"variant", "what", "FOPID (tuned): ITAE / settling",
                                    "IOPID (tuned)", "Table 2"};
    if (rt.tuned) header.push_back("FOPID (robust-tuned)");
    r << table(header, rows) << "\n"
      << figure("robustness", "ITAE of each gain set on each plant and operator variant");
    robust_tuning_section(r, s);
  }

  r << "## " << next + 3 << ". Claims\n\n";
  for (const Track& t : s.tracks) {
    std::vector<std::vector<std::string>> rows;
    for (const Claim& c : t.claims)
      rows.push_back({c.section, c.claim, c.paper, c.measured, "**" + c.verdict + "**", c.rule});
    r << "### On the " << (t.key == "paper" ? "paper's task" : "feasible task") << " ("
      << t.description << ")\n\n"
      << table({"section", "claim", "paper", "measured", "verdict", "rule"}, rows, true) << "\n";
  }
  r << "## Where this model and the paper differ\n\n"
    << (is_paper_robot(base)
            ? "- The inertial parameters are ARTE's set for the lighter M-710iC/50; the paper "
              "does not publish its own. Gravity and inertia differ from the real /70, so torque "
              "levels, feasibility and the best gains differ too.\n"
            : "- The robot is not the paper's FANUC M-710iC/70: torque levels, feasibility and "
              "the best gains are this robot's, and the paper's figures are not a target.\n")
    << "- The paper does not give the initial offset, the impulse size and width, the noise "
       "level or the IOPID's gains; the choices above are ours, and the conclusions about the "
       "impulse and the noise depend on them.\n"
    << "- The paper's IOPID is not specified beyond λ = μ = 1; here it is tuned with the same "
       "optimiser, budget and cost as the FOPID, which is the fair comparison.\n";
  return r.str();
}

void write_outputs(const Study& s) {
  namespace fs = std::filesystem;
  const fs::path& dir = s.options.out_dir;
  // error_code overload: a folder that cannot be made is a runtime_error naming it, not a
  // filesystem_error out of the library.
  const auto make_folder = [](const fs::path& folder) {
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec)
      throw std::runtime_error(folder.string() + ": cannot create the folder: " + ec.message());
  };
  for (const char* sub : {"data", "scenarios", "figures"}) make_folder(dir / sub);
  // One set: nothing is renamed into place until every file is written, and report.md comes
  // last, so a failure or a kill leaves the previous run's files as they were.
  std::vector<rdyn::FileContent> files;
  for (const Variant& v : s.robustness_variants)
    files.push_back({dir / "scenarios" / (v.key + ".yaml"), v.yaml});
  for (const Track& t : s.tracks) {
    for (const Variant* v :
         {&t.nominal, &t.impulse, &t.noise, &t.noise_other, &t.noise_other_reference})
      if (!v->key.empty()) files.push_back({dir / "scenarios" / (v->key + ".yaml"), v->yaml});
    const std::array<std::pair<const tuner::TuneOptions*, const tuner::TuneSummary*>, 2> tunes{
        {{&t.fopid_options, &t.fopid_tune}, {&t.iopid_options, &t.iopid_tune}}};
    for (std::size_t k = 0; k < tunes.size(); ++k) {
      const fs::path sub = dir / "tuning" / (t.key + (k == 0 ? "-fopid" : "-iopid"));
      make_folder(sub);
      files.push_back({sub / "result.json", tuner::result_json(*tunes[k].first, *tunes[k].second)});
      files.push_back({sub / "history.csv", tuner::history_csv(*tunes[k].second)});
    }
    for (std::size_t v = 0; v < 3; ++v)
      files.push_back(
          {dir / "data" / (prefixed(t, kCaseVariantKey[v]) + ".csv"), closed_loop_csv(t, v)});
  }
  if (s.robust_tuning.tuned) {
    const RobustTuning& rt = s.robust_tuning;
    files.push_back({dir / "scenarios" / (rt.scenario.key + ".yaml"), rt.scenario.yaml});
    const fs::path sub = dir / "tuning" / "robust-fopid";
    make_folder(sub);
    files.push_back({sub / "result.json", tuner::result_json(rt.options, rt.tune)});
    files.push_back({sub / "history.csv", tuner::history_csv(rt.tune)});
  }
  files.push_back({dir / "data/feasibility.csv", feasibility_csv(s)});
  files.push_back({dir / "data/metrics.csv", metrics_csv(s)});
  files.push_back({dir / "data/tuning_history.csv", tuning_history_csv(s)});
  files.push_back({dir / "data/optimiser_runs.csv", comparison_runs_csv(s)});
  files.push_back({dir / "data/optimiser_summary.csv", comparison_summary_csv(s)});
  files.push_back({dir / "data/robustness.csv", robustness_csv(s)});
  files.push_back({dir / "results.json", results_json(s)});
  files.push_back({dir / "report.md", report_markdown(s)});
  rdyn::write_files_atomically(files);
}

}  // namespace fopid::paper
