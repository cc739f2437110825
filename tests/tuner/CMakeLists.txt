# Tuner tests: GWO (Table 1) and the pagmo baselines on test functions, the GWO's specified
# behaviour on an instrumented problem, thread-count independence, a short tuning on
# scenarios/tune_quick.yaml, the Ceres refinement and `fopid tune`'s files.
fopid_add_gtest(test_tuner SOURCES test_tuner.cpp LIBS fopid_tuner rdyn)
# The batched evaluation: the same search result for every batch width.
fopid_add_gtest(test_batch_tune SOURCES test_batch_tune.cpp LIBS fopid_tuner)
# The robust objective (scenario key `robust`): aggregates, samples, threads and batch width.
fopid_add_gtest(test_robust SOURCES test_robust.cpp LIBS fopid_tuner rdyn)
# Optimiser runs side by side (SolveSideBySide): as alone, thread-count independent, CPU shares;
# the rendezvous's rounds (tuner/src/side_by_side_problem.hpp, internal).
fopid_add_gtest(test_side_by_side SOURCES test_side_by_side.cpp LIBS fopid_tuner)
target_include_directories(test_side_by_side PRIVATE ${PROJECT_SOURCE_DIR}/tuner/src)
# Refinements side by side (RefineSideBySide): each as alone, thread-count independent.
fopid_add_gtest(test_refine_side_by_side SOURCES test_refine_side_by_side.cpp LIBS fopid_tuner)
# `fopid evaluate`: the TuningProblem's costs for any threads and batch width; bad CSV input.
fopid_add_gtest(test_evaluate_command SOURCES test_evaluate_command.cpp LIBS fopid_tuner)
