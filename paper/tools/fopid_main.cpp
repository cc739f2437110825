// fopid: FOPID computed-torque simulation, gain tuning and the paper's reproduction
// (fopid/cli.hpp, fopid/tuner/tune.hpp, fopid/paper/paper.hpp). `fopid tune ...` goes to the
// tuner, `fopid paper ...` to the study, every other subcommand to run_cli.
#include <iostream>
#include <string_view>

#include "fopid/cli.hpp"
#include "fopid/paper/paper.hpp"
#include "fopid/tuner/tune.hpp"

int main(int argc, char** argv) {
  if (argc > 1 && std::string_view(argv[1]) == "tune") {
    return fopid::tuner::run_tune(argc - 1, argv + 1);
  }
  if (argc > 1 && std::string_view(argv[1]) == "paper") {
    return fopid::paper::run_paper(argc - 1, argv + 1, std::cout, std::cerr);
  }
  return fopid::run_cli(argc, argv, std::cout, std::cerr);
}
