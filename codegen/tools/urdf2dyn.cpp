// urdf2dyn: URDF in, closed-form dynamics header out.
//
//   urdf2dyn MODEL.urdf --out DIR [--name NAME] [--root LINK --tip LINK] [--gravity X,Y,Z]
//            [--lock JOINT=VALUE]... [--allow-nonphysical-inertia] [--check] [--max-piece-ops N]
//            [--mass-matrix-lanes auto|always|never]
//
//   urdf2dyn verify MODEL.urdf [--root LINK --tip LINK] [--lock JOINT=VALUE]...
//            [--allow-nonphysical-inertia] [--states N] [--seed S] [--header FILE]
//            [--gravity X,Y,Z]
//
// Writes DIR/NAME.hpp atomically (see rdyn/generator.hpp for what it contains). With --check
// nothing is written; the exit code says whether DIR/NAME.hpp is up to date.
// `verify` compiles the generated code (or --header FILE) as the JIT does and checks it against
// KDL, the templated algorithms and the properties of M and C on N random states; it prints a
// table of worst relative errors (rdyn/verify.hpp) and fails above 1e-9.
// Exit codes: 0 success (or up to date, or verified), 1 runtime failure, stale header (--check),
// verification failure or compiler failure (its log file named), 2 bad usage or bad input (the
// message names the file, element and reason).
#include <CLI/CLI.hpp>

#include <cmath>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "rdyn/generator.hpp"
#include "rdyn/io.hpp"
#include "rdyn/urdf_chain.hpp"
#include "rdyn/verify.hpp"

namespace {

constexpr int kExitRuntimeFailure = 1;
constexpr int kExitBadInput = 2;

struct Arguments {
  std::string urdf;
  std::string out;
  std::string name;
  std::string root;
  std::string tip;
  std::vector<std::string> locks;  // JOINT=VALUE, in the order given
  bool allow_nonphysical_inertia = false;
  std::vector<double> gravity = {0.0, 0.0, -9.81};
  bool check = false;
  std::size_t max_piece_operations = rdyn::kMaxPieceOperations;
  std::string mass_matrix_lanes = "auto";
};

int run(const Arguments& args) {
  const std::filesystem::path urdf_path(args.urdf);
  rdyn::ChainOptions chain_options;
  chain_options.root = args.root;
  chain_options.tip = args.tip;
  for (const std::string& lock : args.locks) rdyn::add_lock(chain_options, lock);
  chain_options.allow_nonphysical_inertia = args.allow_nonphysical_inertia;
  const rdyn::Chain chain = rdyn::load_chain(urdf_path, chain_options);

  rdyn::GeneratorOptions options;
  options.name =
      args.name.empty() ? rdyn::sanitize_identifier(urdf_path.stem().string()) : args.name;
  if (!rdyn::is_valid_identifier(options.name)) {
    std::cerr << "urdf2dyn: --name '" << options.name
              << "' is not a valid C++ identifier or is a keyword\n";
    return kExitBadInput;
  }
  for (const double g : args.gravity) {
    if (!std::isfinite(g)) {
      std::cerr << "urdf2dyn: --gravity must be three finite numbers\n";
      return kExitBadInput;
    }
  }
  options.gravity = {args.gravity[0], args.gravity[1], args.gravity[2]};
  options.source_file_name = urdf_path.filename().string();
  options.source_sha256 = rdyn::sha256_hex(rdyn::read_file(urdf_path));
  std::ostringstream extra;
  if (!args.root.empty()) extra << "--root " << args.root << " ";
  if (!args.tip.empty()) extra << "--tip " << args.tip << " ";
  for (const std::string& lock : args.locks) extra << "--lock " << lock << " ";
  if (args.allow_nonphysical_inertia) extra << "--allow-nonphysical-inertia ";
  if (args.gravity != std::vector<double>{0.0, 0.0, -9.81}) {
    extra << "--gravity " << args.gravity[0] << "," << args.gravity[1] << "," << args.gravity[2]
          << " ";
  }
  if (args.max_piece_operations != rdyn::kMaxPieceOperations) {
    extra << "--max-piece-ops " << args.max_piece_operations << " ";
  }
  options.max_piece_operations = args.max_piece_operations;
  if (args.mass_matrix_lanes != "auto") {
    extra << "--mass-matrix-lanes " << args.mass_matrix_lanes << " ";
    options.mass_matrix_lanes = args.mass_matrix_lanes == "always"
                                    ? rdyn::GeneratorOptions::MassMatrixLanes::kAlways
                                    : rdyn::GeneratorOptions::MassMatrixLanes::kNever;
  }
  options.extra_arguments = extra.str();
  while (!options.extra_arguments.empty() && options.extra_arguments.back() == ' ') {
    options.extra_arguments.pop_back();
  }

  const rdyn::GeneratedHeader header = rdyn::generate_header(chain, options);
  for (const std::string& note : chain.notes) std::cerr << "urdf2dyn: note: " << note << "\n";
  for (const std::string& w : chain.warnings) std::cerr << "urdf2dyn: warning: " << w << "\n";

  const std::filesystem::path target = std::filesystem::path(args.out) / (options.name + ".hpp");
  if (args.check) {
    std::error_code ec;
    if (!std::filesystem::exists(target, ec) || rdyn::read_file(target) != header.text) {
      std::cerr << "urdf2dyn: " << target.string() << " is stale or missing; regenerate with: "
                << "urdf2dyn " << args.urdf << " --out " << args.out << " --name " << options.name
                << (options.extra_arguments.empty() ? "" : " ") << options.extra_arguments << "\n";
      return kExitRuntimeFailure;
    }
    return 0;
  }
  std::filesystem::create_directories(args.out);
  rdyn::write_file_atomically(target, header.text);
  long total = 0;
  for (const rdyn::FunctionStats& s : header.functions) total += s.total();
  std::cout << "urdf2dyn: wrote " << target.string() << " (" << chain.dof() << " DoF, " << total
            << " operations in " << header.functions.size() << " functions)\n";
  return 0;
}

struct VerifyArguments {
  std::string urdf;
  std::string root;
  std::string tip;
  std::vector<std::string> locks;
  bool allow_nonphysical_inertia = false;
  int states = 100;
  std::uint64_t seed = 1;
  std::string header;
  std::vector<double> gravity = {0.0, 0.0, -9.81};
};

int run_verify(const VerifyArguments& args) {
  rdyn::verify::Options options;
  options.chain.root = args.root;
  options.chain.tip = args.tip;
  for (const std::string& lock : args.locks) rdyn::add_lock(options.chain, lock);
  options.chain.allow_nonphysical_inertia = args.allow_nonphysical_inertia;
  if (args.states < 1 || args.states > 1000000) {
    std::cerr << "urdf2dyn verify: --states must be in [1, 1000000]\n";
    return kExitBadInput;
  }
  options.states = args.states;
  options.seed = args.seed;
  options.header_file = args.header;
  for (const double g : args.gravity) {
    if (!std::isfinite(g)) {
      std::cerr << "urdf2dyn verify: --gravity must be three finite numbers\n";
      return kExitBadInput;
    }
  }
  options.gravity = {args.gravity[0], args.gravity[1], args.gravity[2]};
  options.jit.notes = &std::cerr;
  const rdyn::verify::Report report = rdyn::verify::run(args.urdf, options);
  for (const std::string& note : report.notes) std::cerr << "urdf2dyn: note: " << note << "\n";
  for (const std::string& w : report.warnings) std::cerr << "urdf2dyn: warning: " << w << "\n";
  std::cout << rdyn::verify::format_table(report);
  return report.passed() ? 0 : kExitRuntimeFailure;
}

}  // namespace

int main(int argc, char** argv) {
  Arguments args;
  CLI::App app{
      "urdf2dyn: closed-form M(q), C(q, qd), G(q) and friction of a URDF serial chain "
      "as flattened C++"};
  // Not ->required(): `urdf2dyn verify ...` needs neither; checked below for generation.
  app.add_option("urdf", args.urdf, "URDF file");
  app.add_option("--out", args.out, "output folder (created if missing); required");
  app.add_option("--name", args.name, "namespace and header name (default: the file's stem)");
  app.add_option("--root", args.root, "root link (default: the URDF's root)");
  app.add_option("--tip", args.tip, "tip link (default: the single leaf)");
  app.add_option("--lock", args.locks,
                 "lock joint JOINT at VALUE (rad or m), making it fixed; repeatable. Joints off "
                 "the chain are locked at 0 unless given")
      ->type_name("JOINT=VALUE")
      ->allow_extra_args(false);
  app.add_flag("--allow-nonphysical-inertia", args.allow_nonphysical_inertia,
               "accept inertia tensors that violate the triangle inequality (with a warning)");
  app.add_option("--gravity", args.gravity, "gravity in the root frame, m/s^2")
      ->delimiter(',')
      ->expected(3);
  app.add_flag("--check", args.check, "write nothing; exit 1 if the header is stale");
  app.add_option("--max-piece-ops", args.max_piece_operations,
                 "cut functions of more than N operations into helper pieces so that compilers "
                 "need bounded memory (default " +
                     std::to_string(rdyn::kMaxPieceOperations) +
                     "; 0: never; lower values are for tests)");
  app.add_option("--mass-matrix-lanes", args.mass_matrix_lanes,
                 "mass_matrix for double with GCC or Clang: carry the bodies' forces on vector "
                 "lanes where that takes fewer operations (auto), whenever the chain suits them "
                 "(always), or never")
      ->check(CLI::IsMember({"auto", "always", "never"}));
  VerifyArguments verify;
  CLI::App* verify_app = app.add_subcommand(
      "verify",
      "check the generated code of MODEL.urdf against KDL, the templated algorithms and the "
      "properties of M and C on random states; exit 1 above 1e-9");
  verify_app->add_option("urdf", verify.urdf, "URDF file")->required();
  verify_app->add_option("--root", verify.root, "root link (default: the URDF's root)");
  verify_app->add_option("--tip", verify.tip, "tip link (default: the single leaf)");
  verify_app->add_option("--lock", verify.locks, "lock joint JOINT at VALUE (rad or m); repeatable")
      ->type_name("JOINT=VALUE")
      ->allow_extra_args(false);
  verify_app->add_flag("--allow-nonphysical-inertia", verify.allow_nonphysical_inertia,
                       "accept inertia tensors that violate the triangle inequality");
  verify_app->add_option("--states", verify.states, "random states checked (default 100)");
  verify_app->add_option("--seed", verify.seed, "seed of the random states (default 1)")
      ->check(CLI::Validator(
          [](const std::string& text) -> std::string {
            // CLI11 would wrap "-1" to 2^64 - 1 in the unsigned seed.
            return !text.empty() && text.front() == '-' ? "must be >= 0, got " + text : "";
          },
          "S >= 0"));
  verify_app->add_option("--header", verify.header,
                         "check this header (written by urdf2dyn) instead of generating one");
  verify_app
      ->add_option("--gravity", verify.gravity,
                   "gravity in the root frame, m/s^2, as given to urdf2dyn (default 0,0,-9.81)")
      ->delimiter(',')
      ->expected(3);
  app.require_subcommand(0, 1);
  try {
    app.parse(argc, argv);
    if (verify_app->parsed()) {
      // `urdf2dyn A.urdf --out D verify A.urdf` would ignore A.urdf and --out D.
      for (const CLI::Option* option : app.get_options()) {
        if (option->count() > 0) {
          throw CLI::ValidationError(option->get_name(),
                                     "given before 'verify': it belongs to writing a header, "
                                     "and verify takes its own options after its name");
        }
      }
    } else {
      if (args.urdf.empty()) throw CLI::RequiredError("urdf");
      if (args.out.empty()) throw CLI::RequiredError("--out");
    }
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  }
  // As in fopid: under a file-size limit the write fails with EFBIG instead of SIGXFSZ killing
  // the process with a temporary left behind.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    return verify_app->parsed() ? run_verify(verify) : run(args);
  } catch (const rdyn::jit::Error& e) {
    // A compiler failure names its log (e.what() says where).
    std::cerr << "urdf2dyn: " << e.what() << "\n";
    return kExitRuntimeFailure;
  } catch (const rdyn::ModelError& e) {
    std::cerr << "urdf2dyn: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "urdf2dyn: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "urdf2dyn: " << e.what() << "\n";
    return kExitRuntimeFailure;
  }
}
