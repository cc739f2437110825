# Simulator tests: dynamics registry, reference, closed loop vs the fractional error equation
# oracle, metrics, scenario corpus, CLI. Data: tests/data/bad_scenarios, tests/data/oracles.
fopid_add_gtest(test_simulator SOURCES test_simulator.cpp test_boundary.cpp LIBS fopid_simulator rdyn)
fopid_add_gtest(test_closed_loop SOURCES test_closed_loop.cpp LIBS fopid_simulator)
fopid_add_gtest(test_scenarios SOURCES test_scenarios.cpp LIBS fopid_simulator)
