// Tests of the generated headers (tests/codegen/CMakeLists.txt: one test binary, test_generated,
// from several translation units, one or a few models each, so that they compile in parallel).
// This one: the Fanuc generated with --max-piece-ops 100 (every function cut into pieces),
// against the same tests and against the unsplit code.
#include "fanuc_m710ic70_split/fanuc_m710ic70_split.hpp"
#include "generated_common.hpp"

namespace generated_test {
namespace {

GENERATED_MODEL_OF(fanuc_m710ic70_split, fanuc_m710ic70)

INSTANTIATE_TYPED_TEST_SUITE_P(FanucSplit, GeneratedTest,
                               ::testing::Types<fanuc_m710ic70_split_model>);

TEST(SplitFunctions, AreCutIntoPiecesInTheDetailNamespaceFanuc) {
  // Taking the address instantiates the pieces: they exist, and are templates on the scalar.
  EXPECT_NE(&fanuc_m710ic70_split::detail::inverse_dynamics_part4<double>, nullptr);
}

TEST(SplitFunctions, MatchUnsplitCodeFanuc) {
  expect_split_matches_whole(functions_of<fanuc_m710ic70_split_model>(), fanuc_m710ic70_functions(),
                             "fanuc_m710ic70.urdf");
}

}  // namespace
}  // namespace generated_test
