// Runs a `fopid` subcommand in-process (fopid::tuner::run_tune, run_evaluate, ...: the
// subcommand's app alone) and keeps its exit code, stdout and stderr, for the CLI tests.
#pragma once

#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace fopid_test {

struct CliRun {
  int code = -1;
  std::string out, err;
};

// run(argc, argv, out, err) on {command, args...} (argv[0] is the subcommand's name).
template <class Run>
CliRun run_cli(Run run, const std::string& command, std::vector<std::string> args) {
  args.insert(args.begin(), command);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  std::ostringstream o, e;
  CliRun r;
  r.code = run(static_cast<int>(argv.size()), argv.data(), o, e);
  r.out = o.str();
  r.err = e.str();
  return r;
}

}  // namespace fopid_test
