// fopid: FOPID computed-torque simulation of a robot arm (see fopid/cli.hpp).
#include <iostream>

#include "fopid/cli.hpp"

int main(int argc, char** argv) {
  return fopid::run_cli(argc, argv, std::cout, std::cerr);
}
