// fopid: FOPID computed-torque simulation, gain tuning and the paper's reproduction
// (fopid/cli.hpp, fopid/tuner/tune.hpp, fopid/tuner/evaluate.hpp, fopid/paper/paper.hpp). One CLI11
// app on which each layer registers its subcommands, so `fopid --help` lists them all.
#include <CLI/CLI.hpp>
#include <iostream>

#include "fopid/cli.hpp"
#include "fopid/paper/paper.hpp"
#include "fopid/tuner/evaluate.hpp"
#include "fopid/tuner/tune.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fopid: fractional-order PID computed-torque control of a robot arm"};
  app.name("fopid");
  app.require_subcommand(1);
  app.footer(
      "Exit codes: 0 ok, 1 runtime failure, 2 bad usage or bad input,\n"
      "3 (check) the reference is infeasible under the torque limits.");
  fopid::CommandContext context{.out = &std::cout, .err = &std::cerr};
  fopid::add_simulate_commands(app, context);
  fopid::tuner::add_tune_command(app, context);
  fopid::tuner::add_evaluate_command(app, context);
  fopid::paper::add_paper_command(app, context);
  return fopid::run_app(app, context, argc, argv);
}
