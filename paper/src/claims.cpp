// The claims table of `fopid paper`: each claim of sections 4.1–4.3 (and Table 2) of
// Rezali et al. (2023), the number this run measured for it, and a verdict by a stated rule.
// The rules are deliberately simple and written next to each verdict in the report, so a
// reader can disagree with a threshold and still read the number.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "comparison.hpp"
#include "study.hpp"
#include "verdicts.hpp"

namespace fopid::paper {

namespace {

using verdict::kNotTested;

std::string num(double v, int digits = 3) {
  if (!std::isfinite(v)) return "∞";
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

double max_settling(const Metrics& m) {
  return m.settling_time.maxCoeff();
}

bool all_settled(const Metrics& m) {
  return std::all_of(m.settled.begin(), m.settled.end(), [](bool b) { return b; });
}

// Σ_i v_i / limit_i: a per-joint quantity made comparable across joints.
double relative_sum(const JointVector& v, const JointVector& limit) {
  return (v.array() / limit.array()).sum();
}

double relative_max(const JointVector& v, const JointVector& limit) {
  return (v.array() / limit.array()).maxCoeff();
}

// Table 2's gains against the tuned FOPID on the same cost.
Claim table2_claim(const Track& t) {
  const double jt = t.table2_evaluation.cost, jf = t.fopid_tune.best_evaluation.cost;
  const double r = jt / std::max(jf, 1e-300);
  return {"Table 2",
          "the Table 2 gains are optimal for this task",
          "optimal",
          "J = ITAE + torque penalty: Table 2 " + num(jt, 4) + ", tuned FOPID " + num(jf, 4) +
              " (" + num(r) + "×)",
          verdict::table2_optimal(r),
          "on our model and cost; holds if Table 2 is within 5 % of the tuned J, partly within "
          "50 %"};
}

// The multi-start spread beside a FOPID-vs-IOPID claim (judged on the best of each).
std::string spread_text(const Track& t) {
  const auto one = [](const char* name, const tuner::TuneSummary& tune) {
    const RestartSpread r = restart_spread(tune);
    return std::string(name) + " " + num(r.best, 4) + " / " + num(r.median, 4) + " / " +
           num(r.worst, 4);
  };
  return " [judged on the best of " + std::to_string(restart_spread(t.fopid_tune).runs) +
         " seeds; tuned J best / median / worst: " + one("FOPID", t.fopid_tune) + ", " +
         one("IOPID", t.iopid_tune) + "]";
}

// The worst ratio over the noised joints of the RMS true-position deviation to the noise σ.
double noise_ratio(const NoiseResponse& r) {
  double ratio = 0.0;
  for (const int j : r.joints)
    ratio = std::max(ratio, r.rms_deviation(j) / std::max(r.noise_std(j), 1e-300));
  return ratio;
}

}  // namespace

std::vector<Claim> evaluate_claims(const Study& s, const Track& t) {
  std::vector<Claim> c;
  const std::string spread = spread_text(t);
  const auto& nominal = t.cases[0];
  const Metrics& f = nominal[kFopid].result.metrics;
  const Metrics& i = nominal[kIopid].result.metrics;
  const Metrics& t2 = nominal[kTable2].result.metrics;
  const JointVector& limit = t.nominal.scenario.effort_limit;

  {  // C1: FOPID converges in about 2 s.
    const double m = max_settling(f);
    const std::string v = verdict::settling(all_settled(f), m);
    c.push_back({"4.1", "FOPID follows the reference after about 2 s (Fig. 5)", "≈ 2 s",
                 "tuned FOPID settles in " + num(m) + " s (slowest joint), Table 2 in " +
                     num(max_settling(t2)) + " s",
                 v,
                 "slowest joint's settling time (band: 2 % of its travel, at least 1e-3 rad): "
                 "holds ≤ 3 s, partly ≤ 5 s"});
  }
  {  // C2: IOPID needs about 6 s, three times the FOPID's time.
    const double ratio = max_settling(i) / std::max(max_settling(f), 1e-9);
    const std::string v = verdict::settling_ratio(ratio);
    c.push_back({"4.1", "IOPID responds in about 6 s, three times slower than FOPID (Fig. 5)",
                 "≈ 6 s, 3×",
                 "tuned IOPID settles in " + num(max_settling(i)) + " s, " + num(ratio) +
                     "× the tuned FOPID",
                 v, "ratio of the slowest joints' settling times: holds ≥ 2, partly > 1.2"});
  }
  {  // C3: smaller errors.
    const double fe = nominal[kFopid].max_error_after_2s, ie = nominal[kIopid].max_error_after_2s;
    const int wins = (f.iae < i.iae) + (fe < ie);
    c.push_back({"4.1", "FOPID has smaller joint errors than IOPID (Fig. 6)", "smaller",
                 "IAE " + num(f.iae) + " vs " + num(i.iae) + " rad·s; max |e| after 2 s " +
                     num(fe) + " vs " + num(ie) + " rad",
                 verdict::wins(wins, 2),
                 "IAE and max |e| for t ≥ 2 s both smaller: holds; one of them: partly"});
  }
  {  // C4: the error vanishes in 2 s with FOPID, persists to ~9 s with IOPID.
    const double fe = nominal[kFopid].error_free_time, ie = nominal[kIopid].error_free_time;
    const std::string v = verdict::error_free(fe, ie);
    c.push_back(
        {"4.1",
         "the FOPID error disappears within 2 s; the IOPID's steady-state error lasts up "
         "to 9 s (Fig. 6)",
         "2 s vs 9 s",
         "every |e_i| ≤ 1e-3 rad from " + num(fe) + " s (FOPID) and from " + num(ie) + " s (IOPID)",
         v, "holds if FOPID ≤ 3 s and IOPID ≥ 7 s; partly if FOPID is earlier"});
  }
  {  // C5: smoother torque.
    const double ft = relative_sum(nominal[kFopid].torque_variation, limit);
    const double it = relative_sum(nominal[kIopid].torque_variation, limit);
    c.push_back({"4.1", "FOPID's control torque is smoother than IOPID's (Fig. 7)", "smoother",
                 "total variation Σ_i Σ_k |Δτ_i| / L_i: " + num(ft) + " vs " + num(it),
                 verdict::smoother(ft / std::max(it, 1e-300)),
                 "holds below 0.9× the IOPID's, partly below 1×"});
  }
  {  // C6: less torque.
    const double fp = relative_max(f.peak_torque_applied, limit);
    const double ip = relative_max(i.peak_torque_applied, limit);
    const double fe = relative_sum(nominal[kFopid].torque_effort, limit);
    const double ie = relative_sum(nominal[kIopid].torque_effort, limit);
    const int wins = (fp < ip) + (fe < ie);
    c.push_back({"4.1", "IOPID needs more torque than FOPID (Fig. 7)", "more for IOPID",
                 "peak |τ|/L " + num(fp) + " vs " + num(ip) + "; ∫|τ|dt / L summed " + num(fe) +
                     " vs " + num(ie) + " s",
                 verdict::wins(wins, 2), "FOPID lower on both: holds; on one: partly"});
  }
  {  // C7: less energy.
    const double r = f.energy / std::max(i.energy, 1e-12);
    c.push_back({"4.1", "FOPID consumes less energy", "less",
                 "∫ Σ|τ_i q̇_i| dt: " + num(f.energy, 4) + " J vs " + num(i.energy, 4) + " J (" +
                     num(r) + "×)",
                 verdict::less_energy(r),
                 "holds below 0.95× the IOPID's energy, partly within ±5 %"});
  }
  for (std::size_t k = 1; k < c.size(); ++k) c[k].measured += spread;  // C2–C7: FOPID vs IOPID
  {  // C8: the torque constraints are respected.
    const double sat = f.saturated_time.sum();
    const double applied = relative_max(f.peak_torque_applied, limit);
    const std::string v = verdict::within_limits(sat, s.base.scenario.horizon);
    std::string feas;
    if (t.key != "paper") {
      feas = "on this task the reference is feasible (" + t.description + ")";
    } else if (s.feasibility.feasible) {
      feas = "the reference is feasible";
    } else {
      feas = "the reference itself needs more than the limit on";
      for (int j = 0; j < s.base.scenario.dof(); ++j)
        if (s.feasibility.margin(j) < 0)
          feas += " joint " + std::to_string(j + 1) + " (" + num(s.feasibility.peak_torque(j), 4) +
                  " > " + num(s.feasibility.limit(j), 4) + " N·m)";
    }
    c.push_back({"4.1 / eq. (23)", "the tuned FOPID respects the torque limits", "respected",
                 "applied peak " + num(100.0 * applied) +
                     " % of the limit; commanded beyond it for " + num(sat) +
                     " s in total (joints summed); " + feas,
                 v,
                 "applied torque is clamped by construction; holds if the command never exceeds "
                 "a limit, partly if for at most 5 % of the run"});
  }
  {  // C9: impulse rejection.
    const ImpulseResponse& r = t.impulse_response[kFopid];
    bool all = !r.joints.empty();
    double worst = 0.0;
    for (const int j : r.joints) {
      all = all && r.recovered[j];
      worst = std::max(worst, r.recovery_time(j));
    }
    std::string peaks;
    for (const int j : r.joints)
      peaks += (peaks.empty() ? "" : ", ") + std::string("J") + std::to_string(j + 1) + " " +
               num(r.peak_deviation(j)) + " rad";
    c.push_back(
        {"4.2.1", "FOPID returns the joints to the reference after the impulse at 5 s (Fig. 9)",
         "returns",
         r.joints.empty()
             ? "no disturbance in the scenario"
             : "peak deviation " + peaks + "; back within 10 % of it after " + num(worst) + " s",
         verdict::impulse_rejected(!r.joints.empty(), all, worst),
         "deviation Δe from the undisturbed run; holds if every disturbed joint is back "
         "within 10 % of its peak deviation within 2 s, partly if before the end; not tested "
         "without a disturbance"});
  }
  {  // C10: noise suppression, on both velocity measurements.
    const NoiseResponse& r = t.noise_response[kFopid];
    const NoiseResponse& o = t.noise_other_response[kFopid];
    const bool clean = t.noise.scenario.noise.empty() ||
                       t.noise.scenario.noise.front().velocity == VelocityMeasurement::kClean;
    const bool both = !t.noise_other.key.empty() && !o.joints.empty();
    const auto describe = [](const NoiseResponse& n, const std::string& how) {
      std::string text;
      for (const int j : n.joints) {
        const double a = n.rms_deviation(j) / std::max(n.noise_std(j), 1e-300);
        text += (text.empty() ? "" : "; ") + std::string("J") + std::to_string(j + 1) + ", " + how +
                ": RMS deviation of the true position " + num(n.rms_deviation(j)) +
                " rad for measurement noise σ = " + num(n.noise_std(j)) + " rad (" + num(a) +
                "×), torque RMS change " + num(n.rms_torque_change(j)) + " N·m";
      }
      return text;
    };
    const std::string own = clean ? "velocity clean" : "velocity differentiated";
    const std::string other = clean ? "velocity differentiated" : "velocity clean";
    std::string text = describe(r, own);
    if (both) text += "; " + describe(o, other);
    const double ratio = noise_ratio(r);
    const double other_ratio = both ? noise_ratio(o) : ratio;
    c.push_back({"4.2.2", "FOPID suppresses the sensor noise on joint 1, 5–7 s (Fig. 11)",
                 "suppressed", r.joints.empty() ? "no noise in the scenario" : text,
                 clean ? verdict::noise_suppressed_both(!r.joints.empty(), ratio, other_ratio)
                       : verdict::noise_suppressed_both(!r.joints.empty(), other_ratio, ratio),
                 "ratio of the RMS true-position deviation (vs the same run without noise) to "
                 "the noise σ, with the velocity measured clean and differentiated from the noisy "
                 "position: holds if both < 0.5, partly if the worse < 1 or one < 0.5; not tested "
                 "without noise"});
  }
  if (t.key != "paper") {  // the optimiser comparison runs on the paper's task only
    c.push_back(table2_claim(t));
    return c;
  }
  const ComparisonStats gwo = comparison_stats(s, tuner::Algorithm::kGwo);
  const ComparisonStats ga = comparison_stats(s, tuner::Algorithm::kSga);
  if (gwo.runs > 0 && ga.runs > 0) {
    const int wins = paired_wins(s, tuner::Algorithm::kGwo, tuner::Algorithm::kSga);
    const bool median_lower = gwo.median_final < ga.median_final;
    const bool majority = 2 * wins > static_cast<int>(std::min(gwo.runs, ga.runs));
    c.push_back({"4.3", "GWO reaches a lower ITAE than GA (Fig. 12)", "lower",
                 "median final J over " + std::to_string(gwo.runs) + " seeds: GWO " +
                     num(gwo.median_final, 4) + " [" + num(gwo.min_final, 4) + ", " +
                     num(gwo.max_final, 4) + "], GA " + num(ga.median_final, 4) + " [" +
                     num(ga.min_final, 4) + ", " + num(ga.max_final, 4) + "]; GWO better on " +
                     std::to_string(wins) + " of " + std::to_string(std::min(gwo.runs, ga.runs)) +
                     " seeds",
                 verdict::lower_cost(median_lower, majority),
                 "same problem and evaluation budget; holds if the median is lower and GWO wins "
                 "on most seeds, partly if one of the two"});
    const double target = ga.median_final;
    const double gwo_t = median_time_to(s, tuner::Algorithm::kGwo, target);
    const double ratio = gwo.median_cpu / std::max(ga.median_cpu, 1e-12);
    c.push_back(
        {"4.3", "GWO has a shorter execution time than GA (Fig. 12)", "shorter",
         std::string(s.options.serial_comparison
                         ? "median CPU time per run (runs one at a time, own cache) for "
                           "the same evaluations: GWO "
                         : "median CPU time per run (side by side, the same batched "
                           "simulation for all, own cache) for the same evaluations: "
                           "GWO ") +
             num(gwo.median_cpu) + " s, GA " + num(ga.median_cpu) + " s (" + num(ratio) + "×" +
             (s.options.serial_comparison
                  ? std::string()
                  : "; of it the algorithm itself GWO " + num(gwo.median_own_cpu, 3) + " s, GA " +
                        num(ga.median_own_cpu, 3) + " s") +
             "); of the " + std::to_string(gwo.fevals) + " evaluations per run GWO simulated " +
             num(gwo.median_simulated, 5) + ", GA " + num(ga.median_simulated, 5) +
             " (median), the others repeats answered from the run's evaluation cache" +
             "; GWO reaches GA's median final J after " + num(gwo_t) + " s CPU and " +
             num(median_evaluations_to(s, tuner::Algorithm::kGwo, target), 5) +
             " evaluations (median)",
         verdict::shorter_time(ratio),
         "judged on CPU time alone (the time to GA's J is shown, not judged): holds if "
         "GWO's run is ≥ 10 % shorter, partly if within +10 %"});
  } else {
    c.push_back({"4.3", "GWO reaches a lower ITAE than GA (Fig. 12)", "lower",
                 "not measured (the comparison did not run)", kNotTested,
                 "needs the comparison runs"});
    c.push_back({"4.3", "GWO has a shorter execution time than GA (Fig. 12)", "shorter",
                 "not measured (the comparison did not run)", kNotTested,
                 "needs the comparison runs"});
  }
  c.push_back(table2_claim(t));
  return c;
}

}  // namespace fopid::paper
