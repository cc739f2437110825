// The robust tuning objective (Scenario::robust, docs/tuner.md "Robust objective"): the
// aggregates against hand-computed values, per-variant evaluations against nominal problems on
// the same plants, a one-variant robust run equal to the nominal tuning, independence of
// threads and batch width, reproducible samples, and the result.json / terminal report.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include <pagmo/problem.hpp>

#include "fopid/batch_simulator.hpp"
#include "fopid/models.hpp"
#include "fopid/scenario_yaml.hpp"
#include "fopid/tuner/global.hpp"
#include "fopid/tuner/problem.hpp"
#include "fopid/tuner/tune.hpp"
#include "rdyn/io.hpp"
#include "rdyn/urdf_chain.hpp"

namespace fs = std::filesystem;
using namespace fopid;
using namespace fopid::tuner;

namespace {

fs::path scenario_path(const std::string& name) {
  return fs::path(FOPID_SOURCE_DIR) / "scenarios" / name;
}

std::shared_ptr<const Scenario> robust_quick() {
  static const std::shared_ptr<const Scenario> s =
      std::make_shared<const Scenario>(load_scenario(scenario_path("robust_quick.yaml")));
  return s;
}

std::shared_ptr<const Scenario> quick() {
  static const std::shared_ptr<const Scenario> s =
      std::make_shared<const Scenario>(load_scenario(scenario_path("tune_quick.yaml")));
  return s;
}

// tune_quick.yaml with `extra` appended.
Scenario quick_with(const std::string& extra) {
  const std::string text = rdyn::read_file(scenario_path("tune_quick.yaml")) + extra;
  return parse_scenario(text, "quick_robust.yaml", fs::path(FOPID_SOURCE_DIR) / "scenarios");
}

// A copy of `sc` with another aggregate.
std::shared_ptr<const Scenario> with_aggregate(const Scenario& sc, RobustAggregate a,
                                               double alpha) {
  Scenario copy = sc;
  copy.robust.aggregate = a;
  copy.robust.alpha = alpha;
  return std::make_shared<const Scenario>(std::move(copy));
}

const pagmo::vector_double kX = {40.0, 20.0, 30.0, 0.6, 0.7};

}  // namespace

TEST(RobustAggregate, HandComputedValuesAndBoundaries) {
  const std::vector<double> c = {3.0, 1.0, 4.0, 2.0};  // sorted down: 4 3 2 1
  EXPECT_DOUBLE_EQ(robust_aggregate(RobustAggregate::kMean, 0.9, c), 2.5);
  EXPECT_DOUBLE_EQ(robust_aggregate(RobustAggregate::kWorst, 0.9, c), 4.0);
  // m = (1 − α) N: m = 1 → the worst; m = 2 → mean of the worst two; fractional m weights the
  // next one; m < 1 → the worst; m → N → the mean.
  EXPECT_DOUBLE_EQ(robust_aggregate(RobustAggregate::kCvar, 0.75, c), 4.0);
  EXPECT_DOUBLE_EQ(robust_aggregate(RobustAggregate::kCvar, 0.5, c), 3.5);
  EXPECT_DOUBLE_EQ(robust_aggregate(RobustAggregate::kCvar, 0.25, c), 3.0);
  EXPECT_NEAR(robust_aggregate(RobustAggregate::kCvar, 0.6, c), (4.0 + 0.6 * 3.0) / 1.6, 1e-14);
  EXPECT_NEAR(robust_aggregate(RobustAggregate::kCvar, 0.01, c), (4.0 + 3.0 + 2.0 + 0.96) / 3.96,
              1e-14);
  EXPECT_DOUBLE_EQ(robust_aggregate(RobustAggregate::kCvar, 0.9, c), 4.0);
  EXPECT_NEAR(robust_aggregate(RobustAggregate::kCvar, 1e-12, c), 2.5, 1e-11);
  EXPECT_DOUBLE_EQ(robust_aggregate(RobustAggregate::kCvar, 0.999999, c), 4.0);
  // One variant: every aggregate is its cost.
  const std::vector<double> one = {7.0};
  for (RobustAggregate a :
       {RobustAggregate::kMean, RobustAggregate::kWorst, RobustAggregate::kCvar}) {
    EXPECT_DOUBLE_EQ(robust_aggregate(a, 0.5, one), 7.0) << to_string(a);
  }
  EXPECT_THROW(robust_aggregate(RobustAggregate::kCvar, 0.0, c), std::invalid_argument);
  EXPECT_THROW(robust_aggregate(RobustAggregate::kCvar, 1.0, c), std::invalid_argument);
  EXPECT_THROW(robust_aggregate(RobustAggregate::kMean, 0.5, std::vector<double>{}),
               std::invalid_argument);
  for (const char* name : {"mean", "worst", "cvar"}) {
    ASSERT_TRUE(parse_robust_aggregate(name)) << name;
    EXPECT_EQ(to_string(*parse_robust_aggregate(name)), name);
  }
  EXPECT_FALSE(parse_robust_aggregate("median"));
}

TEST(RobustScenario, ParsesVariantsAndSamples) {
  const Scenario& sc = *robust_quick();
  ASSERT_EQ(sc.robust.variants.size(), 7u);
  EXPECT_EQ(sc.robust.variants[0].name, "nominal");
  EXPECT_EQ(sc.robust.variants[0].plant, sc.model);  // no mismatch: the nominal plant itself
  EXPECT_EQ(sc.robust.variants[1].mismatch.payload_mass, 1.0);
  EXPECT_NE(sc.robust.variants[1].plant, sc.model);
  EXPECT_EQ(sc.robust.variants[4].mismatch.friction_scale, (std::vector<double>{1.5, 1.5}));
  EXPECT_EQ(sc.robust.variants[5].name, "sample_1");
  EXPECT_EQ(sc.robust.variants[6].name, "sample_2");
  // The friction of a variant's plant is scaled; the controller's model keeps the nominal.
  EXPECT_DOUBLE_EQ(sc.robust.variants[4].plant->info().damping(0),
                   1.5 * sc.model->info().damping(0));
  EXPECT_DOUBLE_EQ(sc.robust.variants[4].plant->info().coulomb(1),
                   1.5 * sc.model->info().coulomb(1));
  for (std::size_t k = 5; k < 7; ++k) {
    const PlantMismatch& m = sc.robust.variants[k].mismatch;
    EXPECT_GE(m.payload_mass, 0.0);
    EXPECT_LT(m.payload_mass, 2.0);
    ASSERT_EQ(m.link_mass_scale.size(), 2u);
    ASSERT_EQ(m.friction_scale.size(), 2u);
    for (double s : m.link_mass_scale) EXPECT_TRUE(s >= 0.8 && s < 1.2) << s;
    for (double s : m.friction_scale) EXPECT_TRUE(s >= 0.5 && s < 2.0) << s;
  }
}

// The mismatched plants are built concurrently (one JIT compile per plant, in parallel): each
// variant still gets its own plant, the one a build of its modified chain alone gives, and the
// notes come in the variants' order.
TEST(RobustScenario, PlantsBuiltConcurrentlyEachGetsItsOwn) {
  const fs::path cache = fs::path(::testing::TempDir()) / "robust_concurrent_jit";
  fs::remove_all(cache);
  std::ostringstream notes;
  LoadOptions load;
  load.dynamics.notes = &notes;
  load.dynamics.cache_dir = cache;
  const Scenario sc = load_scenario(scenario_path("robust_quick.yaml"), load);
  ASSERT_EQ(sc.robust.variants.size(), 7u);
  const rdyn::Chain nominal = rdyn::load_chain(sc.model_path, {});
  std::size_t compiled = 0;
  for (std::size_t k = 1; k < sc.robust.variants.size(); ++k) {
    const PlantVariant& v = sc.robust.variants[k];
    SCOPED_TRACE(v.name);
    ASSERT_EQ(v.plant->info().code_source, "jit");
    // Built alone, from the cache the concurrent builds filled: the same header.
    const DynamicsPtr alone = make_chain_dynamics(apply_mismatch(nominal, v.mismatch),
                                                  sc.model_path, {.cache_dir = cache});
    EXPECT_EQ(v.plant->info().header_sha256, alone->info().header_sha256);
    for (std::size_t j = 1; j < k; ++j)
      EXPECT_NE(v.plant->info().header_sha256, sc.robust.variants[j].plant->info().header_sha256);
    ++compiled;
  }
  // One "compiling" note per mismatched plant, whole lines (not interleaved).
  std::istringstream lines(notes.str());
  std::size_t compiling = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("note: compiling the generated dynamics", 0) == 0) ++compiling;
  }
  EXPECT_EQ(compiling, compiled);
  fs::remove_all(cache);
}

TEST(RobustScenario, SamplesAreReproducibleFromTheSeed) {
  RobustSamples s;
  s.count = 50;
  s.seed = 11;
  s.payload_mass = std::make_pair(0.0, 2.0);
  s.payload_com = std::array<std::pair<double, double>, 3>{
      std::make_pair(-0.1, 0.1), std::make_pair(0.0, 0.0), std::make_pair(0.0, 0.2)};
  s.link_mass_scale = std::make_pair(0.8, 1.2);
  s.friction_scale = std::make_pair(0.5, 2.0);
  const std::vector<PlantMismatch> a = draw_plant_samples(s, 3), b = draw_plant_samples(s, 3);
  s.seed = 12;
  const std::vector<PlantMismatch> c = draw_plant_samples(s, 3);
  ASSERT_EQ(a.size(), 50u);
  double mean_mass = 0.0;
  int differ = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].payload_mass, b[k].payload_mass);
    EXPECT_EQ(a[k].payload_com, b[k].payload_com);
    EXPECT_EQ(a[k].link_mass_scale, b[k].link_mass_scale);
    EXPECT_EQ(a[k].friction_scale, b[k].friction_scale);
    differ += a[k].payload_mass != c[k].payload_mass ? 1 : 0;
    EXPECT_EQ(a[k].payload_com.y(), 0.0);  // lo == hi fixes the value
    EXPECT_TRUE(a[k].payload_com.z() >= 0.0 && a[k].payload_com.z() < 0.2);
    mean_mass += a[k].payload_mass / 50.0;
  }
  EXPECT_EQ(differ, 50);
  // Uniform on [0, 2]: the mean of 50 draws is 1 within 4 standard errors (0.58 / sqrt 50).
  EXPECT_NEAR(mean_mass, 1.0, 4 * 0.58 / std::sqrt(50.0));
  // The first draw from std::mt19937_64(11), by the definition in scenario.hpp.
  std::mt19937_64 engine(11);
  EXPECT_EQ(a[0].payload_mass, static_cast<double>(engine() >> 11) * 0x1.0p-53 * 2.0);
  // The file: the same plants for the same seed, others for another seed.
  std::string text = rdyn::read_file(scenario_path("robust_quick.yaml"));
  const Scenario one = parse_scenario(text, "a.yaml", scenario_path(""));
  text.replace(text.find("seed: 11"), 8, "seed: 12");
  const Scenario other = parse_scenario(text, "b.yaml", scenario_path(""));
  EXPECT_EQ(one.robust.variants[5].mismatch.link_mass_scale,
            robust_quick()->robust.variants[5].mismatch.link_mass_scale);
  EXPECT_NE(one.robust.variants[5].mismatch.link_mass_scale,
            other.robust.variants[5].mismatch.link_mass_scale);
  EXPECT_EQ(one.robust.variants[1].mismatch.payload_mass,
            other.robust.variants[1].mismatch.payload_mass);  // listed variants unchanged
}

// Each variant's cost is that of the nominal objective on a scenario whose plant is that
// variant's, and J is the aggregate of those costs.
TEST(RobustProblem, AggregatesThePerVariantSimulations) {
  const Scenario& sc = *robust_quick();
  const std::size_t nv = sc.robust.variants.size();
  std::vector<double> costs;
  double itae = 0.0;
  for (const PlantVariant& v : sc.robust.variants) {
    Scenario nominal = sc;
    nominal.robust = {};
    nominal.plant = v.plant;
    const Evaluation e = TuningProblem(std::make_shared<const Scenario>(nominal), {}).evaluate(kX);
    costs.push_back(e.cost);
    itae += e.itae / static_cast<double>(nv);
  }
  // The variants differ (the objective is not the nominal one nv times).
  EXPECT_GT(*std::max_element(costs.begin(), costs.end()),
            1.01 * *std::min_element(costs.begin(), costs.end()));
  const TuningProblem mean(robust_quick(), {});
  EXPECT_EQ(mean.variants(), nv);
  const Evaluation e = mean.evaluate(kX);
  ASSERT_EQ(e.variants.size(), nv);
  for (std::size_t k = 0; k < nv; ++k) EXPECT_EQ(e.variants[k].cost, costs[k]) << k;
  EXPECT_NEAR(e.cost, std::accumulate(costs.begin(), costs.end(), 0.0) / nv, 1e-12 * e.cost);
  EXPECT_NEAR(e.itae, itae, 1e-12 * itae);
  EXPECT_EQ(mean.fitness(kX)[0], e.cost);
  std::vector<double> sorted = costs;
  std::sort(sorted.rbegin(), sorted.rend());
  const Evaluation worst =
      TuningProblem(with_aggregate(sc, RobustAggregate::kWorst, 0.9), {}).evaluate(kX);
  EXPECT_EQ(worst.cost, sorted[0]);
  // 7 variants, α = 5/7 within rounding: m = 2, the mean of the two costliest.
  const Evaluation cvar2 =
      TuningProblem(with_aggregate(sc, RobustAggregate::kCvar, 1.0 - 2.0 / 7.0), {}).evaluate(kX);
  EXPECT_NEAR(cvar2.cost, (sorted[0] + sorted[1]) / 2.0, 1e-12 * sorted[0]);
  // α = 0.5: m = 3.5.
  const Evaluation cvar35 =
      TuningProblem(with_aggregate(sc, RobustAggregate::kCvar, 0.5), {}).evaluate(kX);
  EXPECT_NEAR(cvar35.cost, (sorted[0] + sorted[1] + sorted[2] + 0.5 * sorted[3]) / 3.5,
              1e-12 * sorted[0]);
  // The batched evaluation gives the same per-variant costs to the batch tolerance.
  const std::vector<Evaluation> batch = mean.evaluate_batch({kX, {10, 5, 60, 0.3, 0.9}, kX});
  ASSERT_EQ(batch.size(), 3u);
  EXPECT_NEAR(batch[0].cost, e.cost, 3e-13 * e.cost);
  EXPECT_EQ(batch[0].cost, batch[2].cost);
  ASSERT_EQ(batch[0].variants.size(), nv);
  for (std::size_t k = 0; k < nv; ++k) {
    EXPECT_NEAR(batch[0].variants[k].cost, costs[k], 3e-13 * costs[k]) << k;
  }
  // Recording a simulation needs the nominal objective.
  SimulationResult r;
  EXPECT_THROW(mean.evaluate(kX, nullptr, &r), std::invalid_argument);
}

TEST(RobustTuning, OneNominalVariantEqualsTheNominalTuning) {
  const auto robust =
      std::make_shared<const Scenario>(quick_with("robust: {variants: [{name: nominal}]}\n"));
  TuneOptions o;
  o.global.population = 6;
  o.global.generations = 3;
  o.global.seed = 3;
  o.global.threads = 2;
  o.refinement.max_evaluations = 25;
  TuneSummary a, b;
  Tune(o, quick(), &a);
  Tune(o, robust, &b);
  EXPECT_EQ(a.best_x, b.best_x);
  EXPECT_EQ(a.best_evaluation.cost, b.best_evaluation.cost);
  EXPECT_EQ(a.global.best_f, b.global.best_f);
  ASSERT_EQ(b.best_evaluation.variants.size(), 1u);
  EXPECT_EQ(b.best_evaluation.variants[0].cost, a.best_evaluation.cost);
}

TEST(RobustTuning, IndependentOfThreadsAndBatchWidth) {
  const auto run = [](int threads, int lanes) {
    TuneOptions o;
    o.global.population = 6;
    o.global.generations = 2;
    o.global.seed = 5;
    o.global.threads = threads;
    o.problem.batch_lanes = lanes;
    o.refinement.max_evaluations = 15;
    TuneSummary s;
    Tune(o, robust_quick(), &s);
    return s;
  };
  const TuneSummary one = run(1, 0), two = run(2, 0);
  EXPECT_EQ(one.best_x, two.best_x);
  EXPECT_EQ(one.best_evaluation.cost, two.best_evaluation.cost);
  EXPECT_EQ(one.global.history.back().best_cost, two.global.history.back().best_cost);
  // The global stage with one simulate() per candidate and with SIMD lanes: the same search.
  const auto global = [](int lanes, int threads) {
    ProblemOptions po;
    po.batch_lanes = lanes;
    GlobalOptions g;
    g.population = 6;
    g.generations = 1;
    g.seed = 5;
    g.threads = threads;
    GlobalSummary s;
    SolveGlobal(g, pagmo::problem{TuningProblem(robust_quick(), po)}, &s);
    return s;
  };
  const GlobalSummary scalar = global(1, 2);
  for (SimdArch arch : supported_simd_archs()) {
    const GlobalSummary batched = global(simd_lanes(arch), 1);
    EXPECT_EQ(batched.best_x, scalar.best_x) << to_string(arch);
    EXPECT_LE(std::abs(batched.best_f - scalar.best_f), 3e-13 * std::abs(scalar.best_f));
  }
  // The best J of the run is the aggregate at its best point.
  EXPECT_EQ(one.best_evaluation.cost, TuningProblem(robust_quick(), {}).evaluate(one.best_x).cost);
}

TEST(RobustTuning, ResultJsonAndTable) {
  TuneOptions o;
  o.global.population = 6;
  o.global.generations = 1;
  o.refine = false;
  const auto sc = with_aggregate(*robust_quick(), RobustAggregate::kCvar, 0.7);
  TuneSummary s;
  Tune(o, sc, &s);
  const json::Json j = json::Json::parse(result_json(o, s));
  ASSERT_TRUE(j["robust"].is_object());
  EXPECT_EQ(j["robust"]["aggregate"], "cvar");
  EXPECT_EQ(j["robust"]["alpha"].get<double>(), 0.7);
  EXPECT_EQ(j["robust"]["value"].get<double>(), j["best"]["evaluation"]["cost"].get<double>());
  ASSERT_EQ(j["robust"]["variants"].size(), 7u);
  std::vector<double> costs;
  for (const auto& v : j["robust"]["variants"]) costs.push_back(v["cost"].get<double>());
  EXPECT_NEAR(robust_aggregate(RobustAggregate::kCvar, 0.7, costs),
              j["robust"]["value"].get<double>(), 1e-12 * j["robust"]["value"].get<double>());
  EXPECT_EQ(j["robust"]["variants"][1]["name"], "payload_1kg");
  EXPECT_EQ(j["robust"]["variants"][1]["mismatch"]["payload_mass"].get<double>(), 1.0);
  EXPECT_EQ(j["robust"]["samples"]["count"], 2);
  // The nominal objective: robust is null, the rest of the file as before.
  TuneSummary n;
  Tune(o, quick(), &n);
  EXPECT_TRUE(json::Json::parse(result_json(o, n))["robust"].is_null());
}

TEST(RobustTuning, CeresRefinementIsRefused) {
  TuneOptions o;
  o.global.generations = 0;
  o.refinement.method = RefineMethod::kCeres;
  TuneSummary s;
  EXPECT_THROW(Tune(o, robust_quick(), &s), std::invalid_argument);
}

// The cost of the robust objective per candidate against the nominal one, in the same run
// (medians of 3): robust_quick's 7 plants, and 7 copies of the nominal plant (the generated
// dynamics; the variants with a mismatch run the templated dynamics). docs/tuner.md quotes it.
TEST(Timing, DISABLED_RobustCostPerVariant) {
  Scenario nominal = *robust_quick();
  nominal.robust = {};
  Scenario copies = *robust_quick();
  for (PlantVariant& v : copies.robust.variants) v.plant = copies.model;
  std::vector<pagmo::vector_double> xs;
  for (int i = 0; i < 24; ++i) xs.push_back({5.0 + 10.0 * i, 2.0 * i, 1.0 + 3.0 * i, 0.3, 0.6});
  const auto seconds = [&](const Scenario& sc) {
    const TuningProblem p(std::make_shared<const Scenario>(sc), {});
    std::vector<double> t;
    for (int r = 0; r < 3; ++r) {
      const auto start = std::chrono::steady_clock::now();
      p.evaluate_batch(xs);
      t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(t.begin(), t.end());
    return t[1];
  };
  const double n = seconds(nominal), c = seconds(copies), r = seconds(*robust_quick());
  std::printf(
      "24 candidates, one thread: nominal %.3f s, 7 nominal plants %.3f s (x%.2f), "
      "robust_quick's 7 plants %.3f s (x%.2f)\n",
      n, c, c / n, r, r / n);
}

TEST(RobustTuning, CommandPrintsThePerVariantTable) {
  const fs::path out = fs::temp_directory_path() / "fopid_test_robust_cli";
  fs::remove_all(out);
  std::vector<std::string> args = {"tune",        scenario_path("robust_quick.yaml").string(),
                                   "--pop",       "6",
                                   "--iters",     "1",
                                   "--no-refine", "--out",
                                   out.string()};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  std::ostringstream o, e;
  ASSERT_EQ(run_tune(static_cast<int>(argv.size()), argv.data(), o, e), 0) << e.str();
  const std::string text = o.str();
  EXPECT_NE(text.find("robust objective: mean over 7 plants = "), std::string::npos) << text;
  for (const char* name : {"nominal", "payload_1kg", "links_-20%", "sample_2"}) {
    EXPECT_NE(text.find(name), std::string::npos) << name;
  }
  const json::Json j = json::Json::parse(rdyn::read_file(out / "result.json"));
  EXPECT_EQ(j["robust"]["value"].get<double>(), j["best"]["evaluation"]["cost"].get<double>());
  fs::remove_all(out);
}
