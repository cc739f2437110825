// `fopid paper`: the whole of section 4 of Rezali et al. (2023) on the default model, as one
// run that writes data, a report with a claims table, and (through matplotlib) the figures.
//
// What it runs (on a base scenario, scenarios/paper.yaml by default; variants are derived from
// it by editing its YAML, and written next to the results so every run can be repeated):
//   1. feasibility of the reference under the torque limits (fopid check);
//   2. tuning under the limits on the nominal variant (no disturbance, no noise): FOPID (five
//      gains) and IOPID (λ = μ = 1) with the same tuner and budget, GWO then the refinement; the
//      scenario's own gains (Table 2 for the paper) are evaluated too;
//   3. tracking from the offset initial state (Figs. 5–7), FOPID vs IOPID vs Table 2;
//   4. the impulse at t = 5 s (Figs. 8–9) and the sensor noise on joint 1, 5–7 s (Figs. 10–11),
//      each alone, so its effect is the difference from the nominal run;
//   5. GWO against GA and the other pagmo baselines (Fig. 12): the same problem and the tuning
//      budget of evaluations, ten seeds, every run side by side (or one at a time), median and
//      spread;
//   6. robustness beyond the paper: the three gain sets on plants with a payload and ±20 %
//      masses, and with the other fractional-operator methods; beside them a FOPID tuned for
//      the worst case over the nominal plant and those plant variants (scenario key `robust`,
//      a small budget: Budget::robust_*).
//
// What it writes in DIR (every file atomically; DIR/report.md last but for the figures):
//   report.md            tables and the claims table (paper vs measured, with a verdict)
//   results.json         every number of the report, budgets, seeds, versions, command
//   data/*.csv           the data behind each figure
//   scenarios/*.yaml     the scenario variants exactly as run
//   tuning/<task>-{fopid,iopid}/, tuning/robust-fopid/: result.json, history.csv as
//                        `fopid tune` writes them
//   figures/*.png, *.svg by paper/plot_paper.py (system python3 with matplotlib)
//
// Usage (library)
//   fopid::paper::PaperOptions o;  o.out_dir = "out/paper";  o.budget = quick_budget();
//   fopid::paper::PaperSummary s;
//   fopid::paper::RunPaper(o, &s);   // throws on bad input; s.claims, s.wall_seconds
#pragma once

#include <array>
#include <atomic>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "fopid/cli.hpp"
#include "fopid/tuner/global.hpp"

namespace fopid::paper {

// Evaluation budgets. The defaults are the full study; quick_budget() a small one for tests.
struct Budget {
  unsigned population = 30;    // tuning: wolves (Table 1)
  unsigned generations = 100;  // tuning: iterations
  // Tuning: global runs per controller from seeds seed .. seed + restarts − 1 (each refined;
  // the best refined J is kept, the spread is reported).
  unsigned restarts = 5;
  // Refinement after the global stage (the tuner's default method, BOBYQA): simulations at most.
  int refine_evaluations = 300;
  // Fig. 12: every algorithm gets population × (generations + 1) evaluations per seed (the
  // tuning budget), runs one at a time.
  unsigned compare_population = 30;
  unsigned compare_generations = 100;
  unsigned compare_seeds = 10;  // seeds 1 .. compare_seeds
  // Penalty-weight sensitivity (w = 1, 10, 100): the FOPID tuned again per weight, one seed,
  // a smaller budget (GWO population × generations, then at most refine_evaluations).
  unsigned sensitivity_population = 20;
  unsigned sensitivity_generations = 20;
  int sensitivity_refine_evaluations = 100;
  // Robust tuning: the FOPID tuned once (seed PaperOptions::seed) on the last task's tracking
  // variant for the worst J over the nominal plant and the robustness stage's plant variants.
  // Each candidate costs one run per plant, and a plant with a mismatch runs the templated
  // dynamics (docs/tuner.md "Robust objective"), hence the small budget.
  unsigned robust_population = 12;
  unsigned robust_generations = 12;
  int robust_refine_evaluations = 60;
};

// 6 × 3 tuning × 2 restarts, 20 refinement simulations, 6 × 2 × 2 seeds; robust tuning 4 × 2 + 16
Budget quick_budget();

struct PaperOptions {
  // This default, when it is not found from the working directory, is the shipped copy
  // (data_dir() / "scenarios/paper.yaml", fopid/models.hpp).
  std::filesystem::path scenario = "scenarios/paper.yaml";
  std::filesystem::path out_dir = "out/paper";
  Budget budget;
  bool quick = false;  // recorded in the report (the budget is what counts)
  unsigned seed = 1;   // the tuning seed (FOPID and IOPID)
  int threads = 0;     // 0 = all cores
  std::vector<tuner::Algorithm> comparison{tuner::Algorithm::kGwo, tuner::Algorithm::kSga,
                                           tuner::Algorithm::kPso, tuner::Algorithm::kDe,
                                           tuner::Algorithm::kCmaes};
  // The comparison's runs one at a time (each timed alone by the process's CPU clock) instead
  // of side by side (fopid/tuner/side_by_side.hpp: every run at once, their candidates in one
  // batch; CPU time per run = its own thread + its share of the batches). Side by side is
  // about 5× faster on 2 cores (docs/paper.md); one at a time, sga, de and cmaes simulate one
  // candidate at a time.
  bool serial_comparison = false;
  bool plots = true;                                  // run the plotting script at the end
  std::filesystem::path python = "/usr/bin/python3";  // Debian's, where python3-matplotlib is
  std::filesystem::path plot_script;                  // empty: next to the executable (see below)
  std::string command_line;                           // recorded in the report
  std::function<void(const std::string&)> progress;   // one line per stage; may be empty
  // Called with in-stage progress (e.g. "iteration 12/100 best 3.2"); may be empty.
  std::function<void(const std::string&)> status;
  // When the output is not a terminal (status empty): a line per tenth of each tuning run and
  // of the optimiser comparison, with the time left (fopid/progress.hpp); null = none.
  std::ostream* progress_log = nullptr;
  const std::atomic<bool>* stop = nullptr;  // SIGINT: stages end early, results still written
};

// One claim of sections 4.1–4.3 and what this run measured.
struct Claim {
  std::string section;         // "4.1", ...
  std::string claim;           // what the paper says
  std::string paper;           // the paper's figure, e.g. "≈ 2 s"
  std::string measured;        // our number(s)
  std::string verdict;         // "holds", "partly", "does not hold", "not tested"
  std::string rule;            // how the verdict follows from the numbers
  std::string task = "paper";  // or "feasible" (limits raised where the reference needs it)
};

struct PaperSummary {
  std::vector<Claim> claims;
  std::array<double, 5> fopid_gains{}, iopid_gains{}, table2_gains{};  // on the paper's task
  bool interrupted = false;
  bool plotted = false;
  double wall_seconds = 0.0;
  std::filesystem::path report;
};

// Runs everything and writes DIR. Throws fopid::ScenarioError / std::invalid_argument on bad
// input (before anything is written), std::runtime_error when a file cannot be written or the
// plotting script fails (the data files and report are complete by then).
void RunPaper(const PaperOptions& options, PaperSummary* summary);

// Where the plotting script is looked for when PaperOptions::plot_script is empty:
// data_dir() / "plot_paper.py" (share/fopid next to bin/, where the build and the install put
// it; FOPID_DATA_DIR overrides).
std::filesystem::path default_plot_script();

// Registers `paper` on the `fopid` app (options as in README.md); `context` must outlive the
// app's parse. Exit codes as fopid/cli.hpp.
void add_paper_command(CLI::App& app, CommandContext& context);

}  // namespace fopid::paper
