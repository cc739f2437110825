// The JIT against compiled-in code on the same URDF (the Fanuc, copied under another name so
// that the registry does not recognise it), in one run, alternating:
//   * first use: make_dynamics on a fresh cache (generate + compile + load) vs the compiled-in
//     load, and the second (cached) load;
//   * ns per mass_and_bias at random states;
//   * ms per 10 s simulation of scenarios/paper.yaml (controller and plant on the model);
//   * ms per candidate of a batched simulation (simulate_batch, the widest lanes, 8 candidates
//     per call), where the JIT's own SIMD kernels run (the compiled-in model's are built with
//     the project).
// Prints medians and the ratio JIT / compiled-in for each. Writes only to a temporary folder
// (its own cache; removed at the end).
//   build/bin/bench_jit [rounds]       (default 7)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include <unistd.h>

#include "fopid/batch_simulator.hpp"
#include "fopid/models.hpp"
#include "fopid/scenario_yaml.hpp"
#include "fopid/simulator.hpp"
#include "rdyn/io.hpp"

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// ns per mass_and_bias over `calls` random states.
double ns_per_call(const fopid::RobotDynamics& d, int calls) {
  const int n = d.dof();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<fopid::JointVector> qs(64, fopid::JointVector(n)), qds(64, fopid::JointVector(n));
  for (int k = 0; k < 64; ++k) {
    for (int i = 0; i < n; ++i) {
      qs[k](i) = u(rng);
      qds[k](i) = u(rng);
    }
  }
  fopid::JointMatrix M;
  fopid::JointVector b;
  double sink = 0.0;
  const auto t0 = Clock::now();
  for (int c = 0; c < calls; ++c) {
    d.mass_and_bias(qs[c & 63], qds[c & 63], M, b);
    sink += M(0, 0) + b(0);
  }
  const double s = seconds_since(t0);
  if (sink == 42.0) std::puts("");  // keeps the loop
  return s * 1e9 / calls;
}

double ms_per_simulation(const fopid::Scenario& sc) {
  const fopid::OperatorBank bank = fopid::OperatorBank::build(sc.gains, sc.operators);
  const auto t0 = Clock::now();
  const fopid::SimulationResult r = fopid::simulate(sc, sc.gains, {.operators = &bank});
  if (r.metrics.diverged) std::puts("diverged?");
  return seconds_since(t0) * 1e3;
}

// ms per candidate of simulate_batch over 8 candidates (the widest lanes of the processor).
double ms_per_batched_candidate(const fopid::Scenario& sc) {
  std::vector<fopid::Gains> gains;
  for (int i = 0; i < 8; ++i) {
    fopid::Gains g = sc.gains;
    g.kp *= 1.0 + 0.01 * i;  // distinct candidates, one (lambda, mu)
    gains.push_back(g);
  }
  const fopid::OperatorBank bank = fopid::OperatorBank::build(sc.gains, sc.operators);
  const std::vector<const fopid::OperatorBank*> banks(gains.size(), &bank);
  const auto t0 = Clock::now();
  const std::vector<fopid::SimulationResult> r =
      fopid::simulate_batch(sc, gains, {.operators = banks});
  if (r.front().metrics.diverged) std::puts("diverged?");
  return seconds_since(t0) * 1e3 / static_cast<double>(gains.size());
}

}  // namespace

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 7;
  const fs::path source = FOPID_SOURCE_DIR;
  const fs::path tmp =
      fs::temp_directory_path() / ("fopid_bench_jit_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const fs::path cache = tmp / "cache";
  const fs::path copy = tmp / "my_robot.urdf";
  fs::copy_file(source / "models" / "fanuc_m710ic70.urdf", copy);
  const fs::path fanuc = source / "models" / "fanuc_m710ic70.urdf";

  // First use and cached use.
  auto t0 = Clock::now();
  const fopid::DynamicsPtr compiled = fopid::make_dynamics(fanuc);
  const double compiled_load = seconds_since(t0);
  t0 = Clock::now();
  const fopid::DynamicsPtr jit =
      fopid::make_dynamics(copy, {.jit = fopid::JitMode::force, .cache_dir = cache});
  const double first_load = seconds_since(t0);
  std::vector<double> cached_loads;
  for (int r = 0; r < 3; ++r) {
    t0 = Clock::now();
    fopid::make_dynamics(copy, {.jit = fopid::JitMode::force, .cache_dir = cache});
    cached_loads.push_back(seconds_since(t0));
  }
  std::printf("dynamics: %s vs %s\n", compiled->info().code_source.c_str(),
              jit->info().code_source.c_str());
  std::printf("load, compiled-in:        %8.3f s\n", compiled_load);
  std::printf("load, JIT first use:      %8.3f s  (extra %.3f s)\n", first_load,
              first_load - compiled_load);
  std::printf("load, JIT cached:         %8.3f s  (median of 3)\n", median(cached_loads));

  // mass_and_bias, alternating.
  std::vector<double> ns_c, ns_j;
  for (int r = 0; r < rounds; ++r) {
    ns_c.push_back(ns_per_call(*compiled, 1000000));
    ns_j.push_back(ns_per_call(*jit, 1000000));
  }
  std::printf(
      "mass_and_bias, compiled-in: %7.1f ns   JIT: %7.1f ns   JIT/compiled-in %.3f "
      "(medians of %d)\n",
      median(ns_c), median(ns_j), median(ns_j) / median(ns_c), rounds);

  // 10 s paper simulation, alternating.
  const std::string yaml = rdyn::read_file(source / "scenarios" / "paper.yaml");
  const std::string jit_yaml =
      std::regex_replace(yaml, std::regex("model: fanuc_m710ic70.urdf"), "model: my_robot.urdf");
  fopid::LoadOptions load;
  load.dynamics.cache_dir = cache;
  load.dynamics.jit = fopid::JitMode::force;
  const fopid::Scenario sc_c = fopid::load_scenario(source / "scenarios" / "paper.yaml", load);
  const fopid::Scenario sc_j = fopid::parse_scenario(jit_yaml, "paper.yaml (copy)", tmp, load);
  std::printf("scenario dynamics: %s vs %s\n", sc_c.model->info().code_source.c_str(),
              sc_j.model->info().code_source.c_str());
  std::vector<double> ms_c, ms_j;
  for (int r = 0; r < rounds; ++r) {
    ms_c.push_back(ms_per_simulation(sc_c));
    ms_j.push_back(ms_per_simulation(sc_j));
  }
  std::printf(
      "10 s simulation, compiled-in: %7.2f ms   JIT: %7.2f ms   JIT/compiled-in %.3f "
      "(medians of %d)\n",
      median(ms_c), median(ms_j), median(ms_j) / median(ms_c), rounds);

  // Batched, alternating.
  std::vector<double> bc, bj;
  for (int r = 0; r < rounds; ++r) {
    bc.push_back(ms_per_batched_candidate(sc_c));
    bj.push_back(ms_per_batched_candidate(sc_j));
  }
  std::printf(
      "batched, %d lanes, per candidate, compiled-in: %6.2f ms   JIT: %6.2f ms   JIT/compiled-in "
      "%.3f (medians of %d; JIT SIMD kernel: %s)\n",
      fopid::default_batch_lanes(), median(bc), median(bj), median(bj) / median(bc), rounds,
      sc_j.model->has_batch_kernel(fopid::supported_simd_archs().back()) ? "yes" : "no");
  fs::remove_all(tmp);
  return 0;
}
