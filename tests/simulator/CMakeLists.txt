# Simulator tests: dynamics registry, reference, closed loop vs the fractional error equation
# oracle, metrics, scenario corpus, CLI. Data: tests/data/bad_scenarios, tests/data/oracles.
fopid_add_gtest(test_simulator SOURCES test_simulator.cpp test_boundary.cpp LIBS fopid_app rdyn)
string(REPLACE ";" "," compiled_models "${FOPID_COMPILED_MODELS}")
target_compile_definitions(test_simulator PRIVATE FOPID_COMPILED_MODELS="${compiled_models}")
fopid_add_gtest(test_closed_loop SOURCES test_closed_loop.cpp LIBS fopid_app)
fopid_add_gtest(test_scenarios SOURCES test_scenarios.cpp LIBS fopid_app nlohmann_json::nlohmann_json)
fopid_add_gtest(test_windup_sensor SOURCES test_anti_windup.cpp test_velocity_sensor.cpp
                LIBS fopid_app nlohmann_json::nlohmann_json)
# The batched simulation against simulate() (every instruction set the processor runs).
fopid_add_gtest(test_batch SOURCES test_batch.cpp LIBS fopid_app)
