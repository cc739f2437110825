// Every committed fuzz finding and every seed input, through the same harness functions the
// libFuzzer executables call (fuzz/harnesses.hpp). A harness aborts the process when an
// invariant breaks, so a failure here is a crash of this test binary: the input being run is
// printed to stderr first.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <ostream>
#include <string>
#include <vector>

#include "harnesses.hpp"

namespace {

namespace fs = std::filesystem;
using Harness = int (*)(const std::uint8_t*, std::size_t);

struct Corpus {
  std::string name;  // test name suffix
  Harness harness;
  std::vector<std::string> dirs;  // relative to the repository root
  bool must_exist;                // refuse an empty corpus (false: no finding committed yet)
};

void PrintTo(const Corpus& corpus, std::ostream* os) {
  *os << corpus.name;
}

std::vector<Corpus> corpora() {
  return {
      {"urdf_codegen_regression",
       &fopid::fuzz::urdf_codegen,
       {"tests/data/fuzz_regression/urdf_codegen"},
       false},
      {"urdf_codegen_seeds",
       &fopid::fuzz::urdf_codegen,
       {"models", "tests/data/good_urdf", "tests/data/bad_urdf", "tests/data/adversarial_urdf"},
       true},
      {"urdf_options_regression",
       &fopid::fuzz::urdf_options,
       {"tests/data/fuzz_regression/urdf_options"},
       false},
      {"urdf_options_seeds", &fopid::fuzz::urdf_options, {"fuzz/seeds/urdf_options"}, true},
      {"urdf_verify_regression",
       &fopid::fuzz::urdf_verify,
       {"tests/data/fuzz_regression/urdf_verify"},
       false},
      {"urdf_verify_seeds",
       &fopid::fuzz::urdf_verify,
       {"fuzz/seeds/urdf_verify", "fuzz/seeds/urdf_options"},
       true},
      {"scenario_yaml_regression",
       &fopid::fuzz::scenario_yaml,
       {"tests/data/fuzz_regression/scenario_yaml"},
       true},
      {"scenario_yaml_seeds",
       &fopid::fuzz::scenario_yaml,
       {"scenarios", "tests/data/bad_scenarios"},
       true},
      {"simulate_gains_regression",
       &fopid::fuzz::simulate_gains,
       {"tests/data/fuzz_regression/simulate_gains"},
       false},
      {"simulate_gains_seeds", &fopid::fuzz::simulate_gains, {"fuzz/seeds/simulate_gains"}, true},
      {"number_table_regression",
       &fopid::fuzz::number_table,
       {"tests/data/fuzz_regression/number_table"},
       false},
      {"number_table_seeds", &fopid::fuzz::number_table, {"fuzz/seeds/number_table"}, true},
  };
}

std::vector<fs::path> files_of(const Corpus& corpus) {
  std::vector<fs::path> files;
  for (const std::string& dir : corpus.dirs) {
    const fs::path path = fs::path(FOPID_SOURCE_DIR) / dir;
    if (!fs::is_directory(path)) continue;
    for (const auto& entry : fs::directory_iterator(path)) {
      if (entry.is_regular_file()) files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

class FuzzCorpus : public ::testing::TestWithParam<Corpus> {};

TEST_P(FuzzCorpus, EveryInputPassesTheHarness) {
  const Corpus& corpus = GetParam();
  const std::vector<fs::path> files = files_of(corpus);
  if (corpus.must_exist) {
    ASSERT_FALSE(files.empty()) << "no input files for " << corpus.name;
  }
  for (const fs::path& file : files) {
    std::cerr << "replaying " << fs::relative(file, FOPID_SOURCE_DIR).string() << "\n";
    const std::string bytes = read_bytes(file);
    EXPECT_EQ(corpus.harness(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0)
        << file;
  }
}

INSTANTIATE_TEST_SUITE_P(Fuzz, FuzzCorpus, ::testing::ValuesIn(corpora()),
                         [](const ::testing::TestParamInfo<Corpus>& info) {
                           return info.param.name;
                         });

}  // namespace
