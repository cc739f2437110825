// RunPaper and the `fopid paper` command (fopid/paper/paper.hpp): options, progress, Ctrl-C,
// and the plotting script run as a child process once the data are written.
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <system_error>
#include <vector>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include "fopid/cli.hpp"
#include "rdyn/io.hpp"
#include "study.hpp"
#include "verdicts.hpp"

extern char** environ;

namespace fopid::paper {

namespace {

// Runs `python script dir` and waits; returns its exit status (or throws if it cannot start).
int run_plotter(const std::filesystem::path& python, const std::filesystem::path& script,
                const std::filesystem::path& dir) {
  const std::string py = python.string(), sc = script.string(), d = dir.string();
  std::vector<char*> argv{const_cast<char*>(py.c_str()), const_cast<char*>(sc.c_str()),
                          const_cast<char*>(d.c_str()), nullptr};
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, py.c_str(), nullptr, nullptr, argv.data(), environ);
  if (rc != 0) {
    throw std::runtime_error("cannot start " + py + ": " + std::strerror(rc));
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("waiting for the plotting script failed");
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// True if `program` can be started as posix_spawnp starts it: a path with a '/' that is an
// executable file, or a name found so on PATH.
bool executable_found(const std::filesystem::path& program) {
  const std::string name = program.string();
  const auto runnable = [](const std::filesystem::path& p) {
    std::error_code ec;
    return std::filesystem::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
  };
  if (name.empty()) return false;
  if (name.find('/') != std::string::npos) return runnable(program);
  const char* path = std::getenv("PATH");
  std::string dirs = path != nullptr ? path : "/usr/bin:/bin";
  for (std::size_t begin = 0; begin <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', begin), dirs.size());
    const std::string dir = dirs.substr(begin, end - begin);
    if (runnable(std::filesystem::path(dir.empty() ? "." : dir) / name)) return true;
    begin = end + 1;
  }
  return false;
}

}  // namespace

std::filesystem::path default_plot_script() {
  const std::filesystem::path shipped = data_dir();  // fopid/models.hpp: share/fopid
  return shipped.empty() ? std::filesystem::path("plot_paper.py") : shipped / "plot_paper.py";
}

void RunPaper(const PaperOptions& options, PaperSummary* summary) {
  if (summary == nullptr) throw std::invalid_argument("RunPaper: null summary");
  *summary = {};
  Study study;
  study.options = options;
  if (std::error_code missing; options.scenario == PaperOptions{}.scenario &&
                               !std::filesystem::exists(options.scenario, missing)) {
    const std::filesystem::path shipped = data_dir() / "scenarios" / "paper.yaml";
    if (std::filesystem::exists(shipped, missing)) study.options.scenario = shipped;
  }
  if (study.options.command_line.empty()) study.options.command_line = "fopid paper";
  const std::filesystem::path script =
      options.plot_script.empty() ? default_plot_script() : options.plot_script;
  std::error_code ec;  // a name the file system refuses (too long, ...) is "not found" too
  if (options.plots && !std::filesystem::exists(script, ec)) {
    throw std::invalid_argument("plotting script not found: " + script.string() +
                                " (give --plot-script, or --no-plots)");
  }
  // Before the minutes of the study, not after them: where it goes, and what plots it.
  rdyn::check_output_folder(options.out_dir, "--out");
  if (options.plots && !executable_found(options.python)) {
    throw std::invalid_argument("--python '" + options.python.string() +
                                "': no such executable (give --python, or --no-plots)");
  }
  run_stages(study);
  if (options.progress) options.progress("[8/8] writing " + options.out_dir.string());
  write_outputs(study);
  for (const Track& t : study.tracks)
    summary->claims.insert(summary->claims.end(), t.claims.begin(), t.claims.end());
  summary->fopid_gains = study.tracks[0].gain_values[kFopid];
  summary->iopid_gains = study.tracks[0].gain_values[kIopid];
  summary->table2_gains = study.tracks[0].gain_values[kTable2];
  summary->interrupted = study.interrupted;
  summary->wall_seconds = study.wall_seconds;
  summary->report = options.out_dir / "report.md";
  if (options.plots) {
    if (options.progress) options.progress("[8/8] figures: " + script.filename().string());
    const int code = run_plotter(options.python, script, options.out_dir);
    if (code != 0) {
      throw std::runtime_error("the plotting script " + script.string() + " exited with " +
                               std::to_string(code) + " (data and report are written)");
    }
    summary->plotted = true;
  }
}

namespace {

// The one global: set by SIGINT, polled by the stages between iterations.
std::atomic<bool> g_interrupted{false};

extern "C" void on_paper_sigint(int) {
  g_interrupted.store(true);
}

}  // namespace

namespace {

int run_paper_command(PaperOptions options, bool seeds_given, bool no_plots,
                      const std::string& command, std::ostream& out, std::ostream& err) {
  if (options.quick) {
    const unsigned seeds = seeds_given ? options.budget.compare_seeds : 2u;
    options.budget = quick_budget();
    options.budget.compare_seeds = seeds;
  }
  options.plots = !no_plots;
  options.command_line = command;
  const bool tty = ::isatty(STDOUT_FILENO) == 1 && &out == &std::cout;
  options.progress = [&out](const std::string& line) { out << line << "\n" << std::flush; };
  if (!tty) options.progress_log = &err;  // a line per tenth of the long stages
  if (tty) {
    options.status = [&out](const std::string& line) {
      out << "\r  " << line << "\033[K" << std::flush;
    };
    const auto stage = options.progress;
    options.progress = [&out, stage](const std::string& line) {
      out << "\r\033[K";
      stage(line);
    };
  }
  g_interrupted.store(false);
  options.stop = &g_interrupted;
  const auto previous = std::signal(SIGINT, on_paper_sigint);
  int code = kExitOk;
  PaperSummary summary;
  try {
    RunPaper(options, &summary);
  } catch (...) {
    code = report_exception(err);
  }
  std::signal(SIGINT, previous == SIG_ERR ? SIG_DFL : previous);
  if (code != kExitOk) return code;
  int holds = 0, partly = 0, fails = 0, untested = 0;
  for (const Claim& c : summary.claims) {  // both tasks
    holds += c.verdict == verdict::kHolds;
    partly += c.verdict == verdict::kPartly;
    fails += c.verdict == verdict::kNot;
    untested += c.verdict == verdict::kNotTested;
  }
  out << (summary.interrupted ? "interrupted: stages stopped early, best so far written\n" : "")
      << "claims: " << holds << " hold, " << partly << " partly, " << fails << " do not hold"
      << (untested > 0 ? ", " + std::to_string(untested) + " not tested" : std::string()) << "\n"
      << "wrote " << summary.report.string() << (summary.plotted ? " and figures/" : "") << " in "
      << summary.wall_seconds << " s\n";
  return kExitOk;
}

}  // namespace

void add_paper_command(CLI::App& parent, CommandContext& context) {
  struct Parsed {
    PaperOptions options;
    bool no_plots = false;
  };
  const auto p = std::make_shared<Parsed>();
  CLI::App* app = parent.add_subcommand(
      "paper", "reproduce section 4 of Rezali et al. (2023): report, data and figures");
  PaperOptions& options = p->options;
  app->add_option("--scenario", options.scenario, "base scenario (default scenarios/paper.yaml)");
  app->add_option("--out", options.out_dir, "output folder (default out/paper)");
  app->add_flag("--quick", options.quick,
                "a small budget (for tests; numbers are not the study's)");
  app->add_option("--seed", options.seed, "tuning seed (default 1)");
  app->add_option("--threads", options.threads, "threads, 0 = all cores (default)")
      ->check(thread_count_check());
  app->add_option("--seeds", options.budget.compare_seeds,
                  "seeds per algorithm in the optimiser comparison (default 10)")
      ->check(CLI::Range(1u, 1000u));
  app->add_flag("--serial-comparison", options.serial_comparison,
                "optimiser comparison one run at a time, each timed alone (slower)");
  app->add_flag("--no-plots", p->no_plots, "write data and report only");
  app->add_option("--python", options.python, "Python with matplotlib (default /usr/bin/python3)");
  app->add_option("--plot-script", options.plot_script,
                  "plotting script (default: share/fopid/plot_paper.py next to bin/)");
  app->callback([p, app, &context] {
    context.code = run_paper_command(p->options, app->count("--seeds") > 0, p->no_plots,
                                     context.command_line, *context.out, *context.err);
  });
}

}  // namespace fopid::paper
