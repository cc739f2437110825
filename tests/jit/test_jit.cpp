// The JIT: a URDF that is not compiled in is generated, compiled into a cache and loaded.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "../common/refusal.hpp"
#include "../common/scratch_dir.hpp"
#include "fopid/batch_simulator.hpp"
#include "fopid/dynamics.hpp"
#include "fopid/models.hpp"
#include "fopid/scenario_yaml.hpp"
#include "rdyn/io.hpp"
#include "rdyn/jit.hpp"
#include "rdyn/urdf_chain.hpp"

namespace fs = std::filesystem;
using namespace fopid;

namespace {

const fs::path kArm7 = fs::path(FOPID_MODELS_DIR) / "arm_7dof.urdf";

fs::path scratch(const std::string& name) {
  return fopid_test::scratch_dir("jit_" + name);
}

double relative_error(const JointMatrix& a, const JointMatrix& b) {
  return (a - b).cwiseAbs().maxCoeff() / (1.0 + b.cwiseAbs().maxCoeff());
}

// Worst relative difference over M, b, τ, G and C at random states.
double worst_difference(const RobotDynamics& x, const RobotDynamics& y) {
  const int n = x.dof();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  double worst = 0.0;
  for (int k = 0; k < 50; ++k) {
    JointVector q(n), qd(n), qdd(n);
    for (int i = 0; i < n; ++i) {
      q(i) = u(rng);
      qd(i) = u(rng);
      qdd(i) = u(rng);
    }
    JointMatrix Mx, My, Cx, Cy;
    JointVector bx, by, tx, ty, gx, gy;
    x.mass_and_bias(q, qd, Mx, bx);
    y.mass_and_bias(q, qd, My, by);
    x.inverse_dynamics(q, qd, qdd, tx);
    y.inverse_dynamics(q, qd, qdd, ty);
    x.gravity(q, gx);
    y.gravity(q, gy);
    x.coriolis_matrix(q, qd, Cx);
    y.coriolis_matrix(q, qd, Cy);
    worst = std::max({worst, relative_error(Mx, My), relative_error(bx, by), relative_error(tx, ty),
                      relative_error(gx, gy), relative_error(Cx, Cy)});
  }
  return worst;
}

// The one entry (.so) of a cache folder.
fs::path only_library(const fs::path& cache) {
  fs::path found;
  int count = 0;
  for (const auto& e : fs::directory_iterator(cache)) {
    if (e.path().extension() == ".so") {
      found = e.path();
      ++count;
    }
  }
  EXPECT_EQ(count, 1) << cache;
  return found;
}

}  // namespace

TEST(Jit, NotCompiledInModelIsJitCompiledAndAgreesWithTemplated) {
  const fs::path cache = scratch("agree");
  std::ostringstream notes;
  const DynamicsPtr jit = make_dynamics(kArm7, {.notes = &notes, .cache_dir = cache});
  EXPECT_EQ(jit->info().code_source, "jit");
  EXPECT_EQ(jit->info().implementation, "generated");
  EXPECT_EQ(jit->info().header_sha256.size(), 64u);
  EXPECT_NE(notes.str().find("compiling"), std::string::npos) << notes.str();
  const DynamicsPtr tpl = make_templated_dynamics(rdyn::load_chain(kArm7));
  EXPECT_EQ(tpl->info().code_source, "templated");
  ASSERT_EQ(jit->dof(), tpl->dof());
  EXPECT_EQ(jit->info().joint_names, tpl->info().joint_names);
  EXPECT_EQ(jit->info().effort_limit, tpl->info().effort_limit);
  EXPECT_EQ(jit->info().damping, tpl->info().damping);
  EXPECT_EQ(jit->info().position_upper, tpl->info().position_upper);
  EXPECT_LT(worst_difference(*jit, *tpl), 1e-12);
  // The header is the one generate_jit_header gives.
  const std::string urdf_sha = rdyn::sha256_hex(rdyn::read_file(kArm7));
  EXPECT_EQ(jit->info().header_sha256,
            rdyn::sha256_hex(rdyn::jit::generate_jit_header(rdyn::load_chain(kArm7), urdf_sha)));
}

TEST(Jit, CompiledInModelsRecordTheirHeader) {
  const fs::path fanuc = fs::path(FOPID_MODELS_DIR) / "fanuc_m710ic70.urdf";
  const DynamicsPtr d = make_dynamics(fanuc);
  EXPECT_EQ(d->info().code_source, "compiled-in");
  // The checked-in header is what add_robot_dynamics generates for the compiled-in model.
  const fs::path header =
      fs::path(FOPID_SOURCE_DIR) / "generated" / "fanuc_m710ic70" / "fanuc_m710ic70.hpp";
  EXPECT_EQ(d->info().header_sha256, rdyn::sha256_hex(rdyn::read_file(header)));
}

TEST(Jit, SecondLoadIsACacheHit) {
  const fs::path cache = scratch("hit");
  std::ostringstream first;
  make_dynamics(kArm7, {.notes = &first, .cache_dir = cache});
  ASSERT_NE(first.str().find("compiling"), std::string::npos);
  const fs::path so = only_library(cache);
  const auto mtime = fs::last_write_time(so);
  std::ostringstream second;
  const DynamicsPtr d = make_dynamics(kArm7, {.notes = &second, .cache_dir = cache});
  EXPECT_EQ(d->info().code_source, "jit");
  EXPECT_EQ(second.str(), "");  // no compile, no note
  EXPECT_EQ(fs::last_write_time(so), mtime);
  // rdyn::jit::load alone compiles no SIMD kernels: an entry of its own, a hit the second time.
  const rdyn::Chain chain = rdyn::load_chain(kArm7);
  const std::string urdf_sha = rdyn::sha256_hex(rdyn::read_file(kArm7));
  const rdyn::jit::Library scalar_only = rdyn::jit::load(chain, urdf_sha, {.cache_dir = cache});
  EXPECT_FALSE(scalar_only.cached);
  EXPECT_NE(scalar_only.path, so);
  const rdyn::jit::Library lib = rdyn::jit::load(chain, urdf_sha, {.cache_dir = cache});
  EXPECT_TRUE(lib.cached);
  EXPECT_EQ(lib.path, scalar_only.path);
  // Entries are named by the key only.
  for (const auto& e : fs::directory_iterator(cache)) {
    EXPECT_TRUE(
        std::regex_match(e.path().filename().string(), std::regex("[0-9a-f]{64}\\.(so|sha256)")))
        << e.path();
  }
}

TEST(Jit, CorruptOrIncompleteEntryIsRebuilt) {
  const fs::path cache = scratch("corrupt");
  const DynamicsPtr tpl = make_templated_dynamics(rdyn::load_chain(kArm7));
  { make_dynamics(kArm7, {.cache_dir = cache}); }  // built, then unloaded
  const fs::path so = only_library(cache);
  fs::resize_file(so, fs::file_size(so) / 2);
  std::ostringstream notes;
  DynamicsPtr d = make_dynamics(kArm7, {.notes = &notes, .cache_dir = cache});
  EXPECT_EQ(d->info().code_source, "jit");
  EXPECT_NE(notes.str().find("rebuilding"), std::string::npos) << notes.str();
  EXPECT_NE(notes.str().find("compiling"), std::string::npos) << notes.str();
  EXPECT_LT(worst_difference(*d, *tpl), 1e-12);
  d.reset();
  // Marker missing: rebuilt too.
  fs::path marker = so;
  marker.replace_extension(".sha256");
  ASSERT_TRUE(fs::remove(marker));
  std::ostringstream again;
  d = make_dynamics(kArm7, {.notes = &again, .cache_dir = cache});
  EXPECT_EQ(d->info().code_source, "jit");
  EXPECT_NE(again.str().find("compiling"), std::string::npos) << again.str();
  EXPECT_TRUE(fs::exists(marker));
}

// A compile killed mid-way (SIGTERM, SIGINT) leaves its .fopid-jit.tmp.* files: the next
// compile into that cache removes those last written over an hour ago, and only those (a
// fresh one may be another process's compile in progress).
TEST(Jit, StaleTemporariesOfAnInterruptedCompileAreRemoved) {
  const fs::path cache = scratch("stale");
  fs::create_directories(cache);
  const fs::path stale = cache / ".fopid-jit.tmp.AbC123.o",
                 fresh = cache / ".fopid-jit.tmp.XyZ789.o";
  rdyn::write_file_atomically(stale, "old");
  rdyn::write_file_atomically(fresh, "new");
  fs::last_write_time(stale, fs::file_time_type::clock::now() - std::chrono::hours(2));
  { make_dynamics(kArm7, {.cache_dir = cache}); }
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(fresh));
}

TEST(Jit, UnwritableCacheFallsBackToTemplatedWithAWarning) {
  const fs::path dir = scratch("unwritable");
  rdyn::write_file_atomically(dir / "a_file", "x");  // the cache would have to be below a file
  std::ostringstream notes;
  const DynamicsPtr d = make_dynamics(kArm7, {.notes = &notes, .cache_dir = dir / "a_file" / "c"});
  EXPECT_EQ(d->info().code_source, "templated");
  EXPECT_NE(notes.str().find("warning"), std::string::npos) << notes.str();
  EXPECT_NE(notes.str().find("a_file"), std::string::npos) << notes.str();
  EXPECT_THROW(make_dynamics(kArm7, {.jit = JitMode::force, .cache_dir = dir / "a_file" / "c"}),
               JitFailure);
}

TEST(Jit, NoCompilerFallsBackToTemplatedWithAWarning) {
  const fs::path cache = scratch("nocompiler");
  std::ostringstream notes;
  const DynamicsOptions options{
      .notes = &notes, .cache_dir = cache, .compiler = "/nonexistent/fopid-test/c++"};
  const DynamicsPtr d = make_dynamics(kArm7, options);
  EXPECT_EQ(d->info().code_source, "templated");
  EXPECT_NE(notes.str().find("warning"), std::string::npos) << notes.str();
  EXPECT_NE(notes.str().find("/nonexistent/fopid-test/c++"), std::string::npos) << notes.str();
  DynamicsOptions forced = options;
  forced.jit = JitMode::force;
  EXPECT_THROW(make_dynamics(kArm7, forced), JitFailure);
  // Through the environment too.
  ASSERT_EQ(::setenv("FOPID_JIT_COMPILER", "/nonexistent/fopid-test/c++", 1), 0);
  std::ostringstream env_notes;
  const DynamicsPtr e = make_dynamics(kArm7, {.notes = &env_notes, .cache_dir = cache});
  ::unsetenv("FOPID_JIT_COMPILER");
  EXPECT_EQ(e->info().code_source, "templated");
  EXPECT_NE(env_notes.str().find("warning"), std::string::npos);
}

TEST(Jit, CompilerFailureNamesItsLogAndFallsBack) {
  const fs::path cache = scratch("compilefail");
  std::ostringstream notes;
  const DynamicsOptions options{.notes = &notes, .cache_dir = cache, .compiler = "/bin/false"};
  const DynamicsPtr d = make_dynamics(kArm7, options);
  EXPECT_EQ(d->info().code_source, "templated");
  const std::string text = notes.str();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, std::regex("(/[^ ]*[0-9a-f]{64}\\.log)"))) << text;
  EXPECT_TRUE(fs::exists(m[1].str())) << m[1].str();
  DynamicsOptions forced = options;
  forced.jit = JitMode::force;
  try {
    make_dynamics(kArm7, forced);
    ADD_FAILURE() << "no JitFailure";
  } catch (const JitFailure& e) {
    EXPECT_NE(std::string(e.what()).find(".log"), std::string::npos) << e.what();
  }
  // Nothing but the log is left (no temporaries, no entry).
  for (const auto& e : fs::directory_iterator(cache)) {
    EXPECT_EQ(e.path().extension(), ".log") << e.path();
  }
}

// A compiler that runs away (here a shell spinning forever) is stopped at the CPU limit
// (FOPID_JIT_CPU_SECONDS, RLIMIT_CPU in the compiler's process) instead of holding the caller:
// the forced JIT fails naming the limit, the default mode falls back to the templated
// algorithms, and no temporaries stay. A limit that is not a whole number is refused by name.
TEST(Jit, RunawayCompilerIsStoppedAtItsCpuLimit) {
  const fs::path cache = scratch("runaway");
  const fs::path spinner = cache.parent_path() / "jit_runaway_compiler.sh";
  {
    std::ofstream f(spinner);
    f << "#!/bin/sh\nwhile :; do :; done\n";
  }
  fs::permissions(spinner, fs::perms::owner_all);
  ASSERT_EQ(::setenv("FOPID_JIT_CPU_SECONDS", "1", 1), 0);
  std::ostringstream notes;
  DynamicsOptions options{.notes = &notes, .cache_dir = cache, .compiler = spinner.string()};
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(make_dynamics(kArm7, options)->info().code_source, "templated");
  EXPECT_NE(notes.str().find("CPU time limit of 1 s"), std::string::npos) << notes.str();
  options.jit = JitMode::force;
  const auto refusal = [&options] {
    return fopid_test::refusal_of<JitFailure>([&options] { make_dynamics(kArm7, options); });
  };
  const std::string stopped = refusal();
  EXPECT_NE(stopped.find("stopped at its CPU time limit of 1 s"), std::string::npos) << stopped;
  EXPECT_NE(stopped.find("FOPID_JIT_CPU_SECONDS"), std::string::npos) << stopped;
  // Two loads of three compiler processes each (the model and its SIMD kernels), each stopped
  // after 1 s of CPU: 7.7 s in all measured, with a build running beside.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 30.0);
  for (const auto& e : fs::directory_iterator(cache)) {
    EXPECT_EQ(e.path().extension(), ".log") << e.path();
  }
  ASSERT_EQ(::setenv("FOPID_JIT_CPU_SECONDS", "a minute", 1), 0);
  const std::string refused = refusal();
  EXPECT_NE(refused.find("FOPID_JIT_CPU_SECONDS is 'a minute', not a whole number of seconds"),
            std::string::npos)
      << refused;
  ::unsetenv("FOPID_JIT_CPU_SECONDS");
}

TEST(Jit, HostileFileNameStaysOutOfTheCachePaths) {
  const fs::path root = scratch("hostile");
  const fs::path cache = root / "cache";
  // Quotes, ';', spaces, '$(...)', '..' and a path of more than 300 characters.
  const fs::path dir = root / "it's \"a\"; $(touch PWNED) dir";
  fs::create_directories(dir);
  std::string stem = "../x'; rm -rf ~; \"y\" ";
  for (std::replace(stem.begin(), stem.end(), '/', '_'); stem.size() < 230;) stem += "z ";
  const fs::path urdf = dir / ".." / dir.filename() / (stem + ".urdf");
  ASSERT_GT(urdf.string().size(), 300u);
  fs::copy_file(kArm7, urdf);
  std::ostringstream notes;
  const DynamicsPtr d = make_dynamics(urdf, {.notes = &notes, .cache_dir = cache});
  EXPECT_EQ(d->info().code_source, "jit") << notes.str();
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (fs::equivalent(e.path().parent_path(), cache)) {
      EXPECT_TRUE(
          std::regex_match(e.path().filename().string(), std::regex("[0-9a-f]{64}\\.(so|sha256)")))
          << e.path();
    } else {
      EXPECT_TRUE(e.path() == cache || fs::equivalent(e.path(), dir) ||
                  fs::equivalent(e.path(), urdf))
          << "unexpected " << e.path();
    }
  }
  EXPECT_FALSE(fs::exists("PWNED"));
}

// Two `fopid simulate` on a fresh cache at the same moment: both compile or one reuses, both
// succeed with the same results.
TEST(Jit, TwoProcessesShareAFreshCache) {
  const fs::path fopid = fs::path(FOPID_BIN_DIR) / "fopid";
  if (!fs::exists(fopid)) GTEST_SKIP() << "no fopid executable (FOPID_BUILD_TUNER=OFF)";
  const fs::path dir = scratch("two_processes");
  fs::copy_file(fs::path(FOPID_MODELS_DIR) / "planar_2r.urdf", dir / "my_2r.urdf");
  std::string yaml = rdyn::read_file(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "tune_quick.yaml");
  yaml = std::regex_replace(yaml, std::regex("model: planar_2r.urdf"), "model: my_2r.urdf");
  rdyn::write_file_atomically(dir / "s.yaml", yaml);
  const char* previous = std::getenv("FOPID_CACHE_DIR");
  const std::string saved = previous != nullptr ? previous : "";
  ASSERT_EQ(::setenv("FOPID_CACHE_DIR", (dir / "cache").c_str(), 1), 0);
  const std::string run = "'" + fopid.string() + "' simulate s.yaml --out ";
  const std::string cmd = "cd '" + dir.string() + "' && (" + run +
                          "o1 >log1 2>&1; echo $? >rc1) & (cd '" + dir.string() + "' && " + run +
                          "o2 >log2 2>&1; echo $? >rc2) & wait";
  const int status = std::system(cmd.c_str());
  if (previous != nullptr) {
    ::setenv("FOPID_CACHE_DIR", saved.c_str(), 1);
  } else {
    ::unsetenv("FOPID_CACHE_DIR");
  }
  ASSERT_EQ(status, 0);
  EXPECT_EQ(rdyn::read_file(dir / "rc1"), "0\n") << rdyn::read_file(dir / "log1");
  EXPECT_EQ(rdyn::read_file(dir / "rc2"), "0\n") << rdyn::read_file(dir / "log2");
  const std::string s1 = rdyn::read_file(dir / "o1" / "summary.json");
  EXPECT_EQ(s1, rdyn::read_file(dir / "o2" / "summary.json"));
  EXPECT_EQ(rdyn::read_file(dir / "o1" / "trajectory.csv"),
            rdyn::read_file(dir / "o2" / "trajectory.csv"));
  EXPECT_NE(s1.find("\"source\": \"jit\""), std::string::npos) << s1;
  only_library(dir / "cache");
}

// A forced JIT that cannot run is a runtime failure (JitFailure, exit 1), not a scenario error.
TEST(Jit, ForcedFailureInAScenarioIsNotABadInput) {
  const fs::path dir = scratch("forced_scenario");
  fs::copy_file(fs::path(FOPID_MODELS_DIR) / "planar_2r.urdf", dir / "my_2r.urdf");
  std::string yaml = rdyn::read_file(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "tune_quick.yaml");
  yaml = std::regex_replace(yaml, std::regex("model: planar_2r.urdf"), "model: my_2r.urdf");
  LoadOptions options;
  options.dynamics.jit = JitMode::force;
  options.dynamics.cache_dir = dir / "cache";
  options.dynamics.compiler = "/nonexistent/fopid-test/c++";
  EXPECT_THROW(parse_scenario(yaml, "s.yaml", dir, options), JitFailure);
  options.dynamics.jit = JitMode::automatic;
  EXPECT_EQ(parse_scenario(yaml, "s.yaml", dir, options).model->info().code_source, "templated");
}

// A URDF whose names are code (string, function and namespace closers, `std::system`): the
// names reach neither the compiler's command line nor the cache's file names, and the model
// compiles and agrees with the templated algorithms. The compiler is a wrapper script that
// records its arguments and runs the recorded compiler.
TEST(Jit, HostileNamesReachTheCompilerOnlyInsideAFile) {
  const fs::path root = scratch("hostile_names");
  const fs::path cache = root / "cache";
  const fs::path argument_log = root / "arguments.txt";
  const fs::path wrapper = root / "c++";
  {
    std::ofstream script(wrapper);
    script << "#!/bin/sh\nprintf '%s\\n' \"$@\" >> '" << argument_log.string() << "'\nexec '"
           << rdyn::jit::recorded_compiler() << "' \"$@\"\n";
  }
  fs::permissions(wrapper, fs::perms::owner_all);
  const fs::path urdf =
      fs::path(FOPID_SOURCE_DIR) / "tests/data/adversarial_urdf/code_closers.urdf";
  const rdyn::Chain chain = rdyn::load_chain(urdf);
  std::ostringstream notes;
  const DynamicsPtr d =
      make_dynamics(urdf, {.notes = &notes, .cache_dir = cache, .compiler = wrapper.string()});
  ASSERT_EQ(d->info().code_source, "jit") << notes.str();
  EXPECT_LT(worst_difference(*d, *make_templated_dynamics(chain)), 1e-12);

  std::ifstream log(argument_log);
  std::vector<std::string> arguments;
  for (std::string line; std::getline(log, line);) arguments.push_back(line);
  ASSERT_FALSE(arguments.empty()) << "the wrapper did not run";
  // Every run (one compile per source, the SIMD kernels' with the widest instruction set's
  // flags, then the link): fixed flags and the cache's temporaries only.
  std::vector<std::string> flags = rdyn::jit::compiler_flags();
  flags.insert(flags.end(),
               {"-c", "-o", "-shared", "-ffp-contract=off", "-mavx2", "-mavx512f", "-mfma"});
  for (const std::string& a : arguments) {
    const bool flag = std::find(flags.begin(), flags.end(), a) != flags.end();
    std::error_code error;  // (a flag has no parent folder)
    const bool cache_file =
        fs::equivalent(fs::path(a).parent_path(), cache, error) &&
        std::regex_match(fs::path(a).filename().string(),
                         std::regex("\\.fopid-jit\\.tmp\\.[A-Za-z0-9]{6}\\.(cpp|o|so)"));
    EXPECT_TRUE(flag || cache_file) << "unexpected compiler argument: " << a;
  }
  EXPECT_EQ(std::count(arguments.begin(), arguments.end(), "-c"), 2);  // scalar, SIMD kernels
  EXPECT_EQ(std::count(arguments.begin(), arguments.end(), "-shared"), 1);
  std::vector<std::string> names = {chain.root_link, chain.tip_link};
  for (const rdyn::Joint& j : chain.joints) names.insert(names.end(), {j.name, j.child_link});
  for (const std::string& name : names) {
    if (name.size() < 3) continue;  // ")" or ";" also occur in flags by chance
    for (const std::string& a : arguments) EXPECT_EQ(a.find(name), std::string::npos) << a;
  }
  for (const auto& e : fs::directory_iterator(cache)) {
    EXPECT_TRUE(
        std::regex_match(e.path().filename().string(), std::regex("[0-9a-f]{64}\\.(so|sha256)")))
        << e.path();
  }
}

// The JIT compiles the model's mass_matrix_and_bias on SIMD lanes for every instruction set the
// processor runs, into the same library: a copy of the Fanuc URDF under another name (so not the
// compiled-in model) gets kernels that give, bit for bit, what the compiled-in model's kernels
// give (the same generated code and flags), and a 7-DoF arm's lanes agree with its scalar
// function up to the instruction set's sin and cos.
TEST(Jit, SimdKernelsForEveryInstructionSetOfTheProcessor) {
  const fs::path dir = scratch("simd");
  fs::copy_file(fs::path(FOPID_MODELS_DIR) / "fanuc_m710ic70.urdf", dir / "my_arm.urdf");
  const DynamicsPtr jit = make_dynamics(dir / "my_arm.urdf", {.cache_dir = dir / "cache"});
  const DynamicsPtr compiled = make_dynamics(fs::path(FOPID_MODELS_DIR) / "fanuc_m710ic70.urdf");
  ASSERT_EQ(jit->info().code_source, "jit");
  ASSERT_EQ(compiled->info().code_source, "compiled-in");
  const DynamicsPtr arm7 = make_dynamics(kArm7, {.cache_dir = dir / "cache"});
  ASSERT_EQ(arm7->info().code_source, "jit");
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  const std::vector<SimdArch> archs = supported_simd_archs();
  ASSERT_FALSE(archs.empty());
  for (SimdArch arch : archs) {
    SCOPED_TRACE(simd_lanes(arch));
    EXPECT_TRUE(jit->has_batch_kernel(arch));
    EXPECT_TRUE(arm7->has_batch_kernel(arch));
    const int w = simd_lanes(arch);
    for (const DynamicsPtr& d : {jit, arm7}) {
      const int n = d->dof();
      std::vector<double> q(n * w), qd(n * w), M(n * n * w), b(n * w), M2(M.size()), b2(b.size());
      double worst = 0.0;
      for (int k = 0; k < 50; ++k) {
        for (double& x : q) x = u(rng);
        for (double& x : qd) x = u(rng);
        d->mass_and_bias_batch(arch, q.data(), qd.data(), M.data(), b.data());
        if (d == jit) {
          compiled->mass_and_bias_batch(arch, q.data(), qd.data(), M2.data(), b2.data());
          EXPECT_EQ(std::memcmp(M.data(), M2.data(), M.size() * sizeof(double)), 0);
          EXPECT_EQ(std::memcmp(b.data(), b2.data(), b.size() * sizeof(double)), 0);
          continue;
        }
        for (int l = 0; l < w; ++l) {  // each lane against the scalar function
          JointVector ql(n), qdl(n), bl;
          JointMatrix Ml;
          for (int i = 0; i < n; ++i) {
            ql(i) = q[i * w + l];
            qdl(i) = qd[i * w + l];
          }
          d->mass_and_bias(ql, qdl, Ml, bl);
          for (int i = 0; i < n; ++i) {
            worst = std::max(worst, std::abs(b[i * w + l] - bl(i)) / (1.0 + std::abs(bl(i))));
            for (int j = 0; j < n; ++j) {
              worst = std::max(
                  worst, std::abs(M[(i * n + j) * w + l] - Ml(i, j)) / (1.0 + std::abs(Ml(i, j))));
            }
          }
        }
      }
      EXPECT_LT(worst, 1e-13);
    }
  }
}

// The batched simulation of a JIT-compiled model runs on its kernels: a scenario on the copy of
// the Fanuc gives the compiled-in model's results bit for bit, on lanes as on the scalar loop.
TEST(Jit, BatchedSimulationOfAJitModelEqualsTheCompiledIn) {
  const fs::path dir = scratch("simd_simulation");
  fs::copy_file(fs::path(FOPID_MODELS_DIR) / "fanuc_m710ic70.urdf", dir / "my_arm.urdf");
  LoadOptions options;
  options.models_dir = FOPID_MODELS_DIR;
  Scenario compiled =
      load_scenario(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "paper.yaml", options);
  compiled.horizon = 2.0;
  Scenario jit = compiled;
  jit.model = make_dynamics(dir / "my_arm.urdf", {.cache_dir = dir / "cache"});
  jit.plant = jit.model;
  ASSERT_EQ(jit.model->info().code_source, "jit");
  std::vector<Gains> gains;
  const double table[][5] = {{131.1, 155, 200, 0.106, 0.99},
                             {80, 40, 120, 0.5, 0.7},
                             {200, 250, 150, 0.3, 0.95},
                             {60, 20, 90, 0.8, 0.5}};
  for (int i = 0; i < 8; ++i) {
    const double* g = table[i % 4];
    gains.push_back(Gains::uniform(6, g[0] + i, g[1], g[2], g[3], g[4]));
  }
  for (SimdArch arch : supported_simd_archs()) {
    const int w = simd_lanes(arch);
    const std::vector<SimulationResult> a = simulate_batch(jit, gains, {.lanes = w});
    const std::vector<SimulationResult> b = simulate_batch(compiled, gains, {.lanes = w});
    for (std::size_t i = 0; i < gains.size(); ++i) {
      EXPECT_EQ(a[i].metrics.cost, b[i].metrics.cost) << w << " lanes, candidate " << i;
      EXPECT_EQ(a[i].steps, b[i].steps);
    }
  }
}
