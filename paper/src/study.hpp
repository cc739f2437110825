// Internal to fopid_paper: the data of one `fopid paper` run, from the stages (study.cpp) to
// the files (report.cpp). See fopid/paper/paper.hpp for what each stage is for.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "fopid/paper/paper.hpp"
#include "fopid/scenario_yaml.hpp"
#include "fopid/simulator.hpp"
#include "fopid/tuner/tune.hpp"

namespace fopid::paper {

// A scenario variant derived from the base scenario's YAML.
struct Variant {
  std::string key;          // "nominal", "impulse", "noise", "payload", ...
  std::string description;  // for the report
  std::string yaml;         // the text it was parsed from (written to DIR/scenarios/)
  Scenario scenario;
};

// Gain sets compared throughout: the tuned FOPID, the tuned IOPID, the scenario's own gains.
enum GainSet { kFopid = 0, kIopid = 1, kTable2 = 2, kGainSets = 3 };
inline constexpr std::array<const char*, kGainSets> kGainSetKey{"fopid", "iopid", "table2"};
inline constexpr std::array<const char*, kGainSets> kGainSetLabel{"FOPID (tuned)", "IOPID (tuned)",
                                                                  "Table 2"};

// One gain set on one of the three closed-loop variants, recorded every control step.
struct CaseRun {
  SimulationResult result;
  JointVector torque_variation;     // Σ_k |τ_k − τ_{k−1}| of the applied torque, N·m
  JointVector torque_effort;        // ∫ |τ_applied| dt, N·m·s
  double error_free_time = 0.0;     // s: after it every |e_i| <= kTightBand until the end
  double max_error_after_2s = 0.0;  // max_i max_{t >= 2 s} |e_i|, rad
};

inline constexpr double kTightBand = 1e-3;  // rad, "the error has disappeared"
// s, T_t of the back-calculation run beside the paper's (docs/simulator.md, "Anti-windup").
inline constexpr double kAntiWindupTrackingTime = 0.1;

// Effect of the impulse: Δe = e(impulse run) − e(nominal run), same gains.
struct ImpulseResponse {
  std::vector<int> joints;        // disturbed joints (0-based)
  JointVector peak_deviation;     // max |Δe_i| after the impulse, rad
  JointVector recovery_time;      // s after the impulse until |Δe_i| <= 10 % of the peak for good
  std::vector<bool> recovered;    // within the run
  double start = 0.0, end = 0.0;  // the pulse, s
};

// Effect of the sensor noise: Δe = e(noise run) − e(nominal run) on the noised joints.
struct NoiseResponse {
  std::vector<int> joints;
  JointVector noise_std;          // rad, the measurement noise
  JointVector rms_deviation;      // RMS of Δe_i inside the window, rad (true position)
  JointVector rms_torque_change;  // RMS of Δτ_i inside the window, N·m
  double start = 0.0, end = 0.0;
};

// One optimiser run of Fig. 12, with its own copy of the problem (its own operator-bank cache),
// run alone (the runs go one after another) and timed by the process's CPU time, which is then
// the run's: every thread of its batches, nothing else.
struct ComparisonRun {
  tuner::Algorithm algorithm = tuner::Algorithm::kGwo;
  unsigned seed = 1;
  tuner::GlobalSummary summary;
  std::vector<double> cpu_seconds;  // per summary.history point: CPU time since the start
  double cpu_total = 0.0;           // s, the whole run
  // s, the algorithm's own thread (side by side only; 0 one at a time, where the process's
  // CPU time cannot tell the algorithm from its simulations).
  double own_cpu = 0.0;
};

struct RobustnessRow {
  std::string variant;
  std::array<Metrics, kGainSets> metrics;
  // The robust-tuned FOPID (RobustTuning) on the same variant; only if has_robust_tuned.
  bool has_robust_tuned = false;
  Metrics robust_tuned;
};

// Beyond the paper: the FOPID tuned on the last task's tracking variant for the worst J over
// the nominal plant and the robustness stage's plant variants (their own `mismatch` nodes), a
// `robust: {aggregate: worst, ...}` scenario (scenarios/robust.yaml), Budget::robust_*, one seed.
struct RobustTuning {
  bool tuned = false;               // false: skipped (stopped before the stage)
  Variant scenario;                 // the tracking task with the `robust` key
  std::vector<std::string> plants;  // the robustness variants it includes, in its order
  tuner::TuneOptions options;
  tuner::TuneSummary tune;  // tune.best_evaluation.variants: nominal, then `plants`
  Gains gains;              // tune.best_gains on every joint
  // The nominal-tuned FOPID (tracks.back()) on the same objective: its per-variant J.
  tuner::Evaluation nominal_tuned;
  double cpu_seconds = 0.0;  // process CPU time over the stage (it runs alone)
  Metrics nominal_run;       // the robust-tuned gains on the tracking variant itself
};

// One pass of tuning and closed-loop runs on one version of the task: the scenario as given
// ("paper"), and, when its reference is infeasible under the limits, the same task with the
// infeasible joints' limits raised just enough ("feasible"), so the controllers can be compared
// on a task they can actually perform.
struct Track {
  std::string key;          // "paper" or "feasible"
  std::string description;  // for the report
  Variant nominal, impulse, noise;
  tuner::TuneOptions fopid_options, iopid_options;
  tuner::TuneSummary fopid_tune, iopid_tune;
  tuner::Evaluation table2_evaluation;  // J on the tuning problem
  std::array<Gains, kGainSets> gains;
  std::array<std::array<double, 5>, kGainSets> gain_values{};
  // cases[variant][gain set], variant 0 nominal, 1 impulse, 2 noise.
  std::array<std::array<CaseRun, kGainSets>, 3> cases;
  std::array<ImpulseResponse, kGainSets> impulse_response;
  std::array<NoiseResponse, kGainSets> noise_response;
  // The noise again with the velocity differentiated from the noisy position (noise[].velocity:
  // differentiated) when the scenario measures it clean, or clean when it differentiates: both
  // sensor models. Its reference is the same measurement without noise (σ = 0), so the filter's
  // own effect on tracking is not counted as noise. Empty keys when the scenario has no noise.
  Variant noise_other, noise_other_reference;
  std::array<std::array<CaseRun, kGainSets>, 2> noise_other_cases;  // [0] reference, [1] noisy
  std::array<NoiseResponse, kGainSets> noise_other_response;
  // Beyond the paper: each gain set on the tracking variant with back-calculation anti-windup
  // (kAntiWindupTrackingTime), gains as tuned without it.
  std::array<Metrics, kGainSets> anti_windup;
  std::vector<Claim> claims;
};

// The FOPID tuned with one penalty weight w (sensitivity table, Budget::sensitivity_*).
struct SensitivityRow {
  double weight = 0.0;
  tuner::TuneSummary tune;
};
inline constexpr std::array<double, 3> kSensitivityWeights{1.0, 10.0, 100.0};

// Spread over a tuning's restarts of the refined J (the global J where a run was not refined).
struct RestartSpread {
  double best = 0.0, median = 0.0, worst = 0.0;
  std::size_t runs = 0;
};
RestartSpread restart_spread(const tuner::TuneSummary& tune);

struct Study {
  PaperOptions options;
  Variant base;
  FeasibilityReport feasibility;
  std::vector<Track> tracks;  // [0] the paper's task; [1] the feasible one, if needed
  std::vector<Variant> robustness_variants;      // of the paper's task, gains of tracks[0]
  std::vector<ComparisonRun> comparison;         // on tracks[0]'s FOPID problem
  unsigned long long comparison_rounds = 0;      // side by side: batches evaluated
  unsigned long long comparison_candidates = 0;  // side by side: candidates over the rounds
  unsigned long long comparison_simulated = 0;   // side by side: of them, those simulated
  double comparison_wall = 0.0;                  // s, the whole comparison stage
  std::vector<RobustnessRow> robustness;
  RobustTuning robust_tuning;
  std::vector<SensitivityRow> sensitivity;  // on tracks[0], one row per kSensitivityWeights
  bool interrupted = false;
  double wall_seconds = 0.0;
};

inline constexpr std::array<const char*, 3> kCaseVariantKey{"nominal", "impulse", "noise"};

// study.cpp: the stages.
void run_stages(Study& study);
// report.cpp: verdicts and files.
std::vector<Claim> evaluate_claims(const Study& study, const Track& track);
void write_outputs(const Study& study);
std::string report_markdown(const Study& study);
std::string results_json(const Study& study);

}  // namespace fopid::paper
