// fopid: FOPID computed-torque simulation and gain tuning of a robot arm (fopid/cli.hpp and
// fopid/tuner/tune.hpp). `fopid tune ...` goes to the tuner, every other subcommand to run_cli.
#include <iostream>
#include <string_view>

#include "fopid/cli.hpp"
#include "fopid/tuner/tune.hpp"

int main(int argc, char** argv) {
  if (argc > 1 && std::string_view(argv[1]) == "tune") {
    return fopid::tuner::run_tune(argc - 1, argv + 1);
  }
  return fopid::run_cli(argc, argv, std::cout, std::cerr);
}
