// Just-in-time compilation of generated dynamics (see rdyn/jit.hpp).
#include "rdyn/jit.hpp"

#include <dlfcn.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <future>
#include <ostream>
#include <sstream>
#include <system_error>

#include "rdyn/generator.hpp"
#include "rdyn/io.hpp"
#include "rdyn/jit_config.hpp"  // generated at configure time: RDYN_JIT_RECORDED_COMPILER

namespace rdyn::jit {

namespace {

std::string env(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr ? std::string(value) : std::string();
}

// A temporary file in `dir` from mkstemps; the name comes from fixed text only.
struct Temporary {
  std::string path;
  int fd = -1;
};

Temporary make_temporary(const std::filesystem::path& dir, const std::string& suffix) {
  std::string pattern = (dir / ".fopid-jit.tmp.XXXXXX").string() + suffix;
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkstemps(name.data(), static_cast<int>(suffix.size()));
  if (fd < 0) {
    throw Error(Error::Kind::no_cache,
                dir.string() + ": cannot create a file in the JIT cache: " + std::strerror(errno));
  }
  return {std::string(name.data()), fd};
}

// Removes the temporaries of compiles that ended without their clean-up (the process killed or
// interrupted mid-compile) and were last written over an hour ago: a live compile writes its
// files within seconds, so another process's own are never touched. Best effort, no throw.
void remove_stale_temporaries(const std::filesystem::path& dir) {
  std::error_code ec;
  const auto now = std::filesystem::file_time_type::clock::now();
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(".fopid-jit.tmp.", 0) != 0) continue;
    std::error_code entry;
    const auto written = std::filesystem::last_write_time(it->path(), entry);
    if (!entry && now - written > std::chrono::hours(1)) std::filesystem::remove(it->path(), entry);
  }
}

void write_all(int fd, const std::string& content, const std::string& path) {
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Error(Error::Kind::no_cache, path + ": write failed: " + std::strerror(errno));
    }
    written += static_cast<std::size_t>(n);
  }
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

// dlopen + the ABI check (and the caller's further symbols); null handle (and `why`) on failure.
std::shared_ptr<void> open_library(const std::string& path, const std::vector<std::string>& extra,
                                   std::string& why) {
  void* raw = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (raw == nullptr) {
    const char* e = ::dlerror();
    why = e != nullptr ? e : "dlopen failed";
    return nullptr;
  }
  std::shared_ptr<void> handle(raw, [](void* h) { ::dlclose(h); });
  for (const char* name :
       {kAbiVersionSymbol, kDofSymbol, kJointNamesSymbol, kPositionLowerSymbol,
        kPositionUpperSymbol, kVelocityLimitSymbol, kEffortLimitSymbol, kDampingSymbol,
        kCoulombSymbol, kMassAndBias, kInverseDynamics, kGravity, kCoriolisMatrix}) {
    if (::dlsym(raw, name) == nullptr) {
      why = std::string("symbol ") + name + " missing";
      return nullptr;
    }
  }
  for (const std::string& name : extra) {
    if (::dlsym(raw, name.c_str()) == nullptr) {
      why = "symbol " + name + " missing";
      return nullptr;
    }
  }
  const auto version = reinterpret_cast<IntFn>(::dlsym(raw, kAbiVersionSymbol));
  if (version() != kAbiVersion) {
    why = "ABI version " + std::to_string(version()) + ", expected " + std::to_string(kAbiVersion);
    return nullptr;
  }
  return handle;
}

// How one compiler process ended: the wait status (-1 with errno set if it could not be
// started) and the CPU time it and the children it waited for used, s.
struct CompilerRun {
  int status = -1;
  int start_errno = 0;
  double cpu_seconds = 0.0;
};

// Runs argv[0] with argv, stdout and stderr to `log_fd`, at most `cpu_seconds` of CPU time per
// process (RLIMIT_CPU: SIGXCPU at the limit, SIGKILL a second later; never above a hard limit
// the caller already has).
CompilerRun run_compiler(const std::vector<std::string>& args, int log_fd, long cpu_seconds) {
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  CompilerRun run;
  const pid_t pid = ::fork();
  if (pid < 0) {
    run.start_errno = errno;
    return run;
  }
  if (pid == 0) {
    // Child: only async-signal-safe calls.
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
    struct rlimit limit {};
    if (::getrlimit(RLIMIT_CPU, &limit) == 0) {
      const auto wanted = static_cast<rlim_t>(cpu_seconds);
      if (limit.rlim_max == RLIM_INFINITY || wanted + 1 <= limit.rlim_max) {
        limit.rlim_cur = wanted;
        limit.rlim_max = wanted + 1;
        ::setrlimit(RLIMIT_CPU, &limit);
      }
    }
    ::execv(argv[0], argv.data());
    static const char kMessage[] = "fopid jit: execv of the compiler failed\n";
    [[maybe_unused]] const ssize_t ignored = ::write(log_fd, kMessage, sizeof kMessage - 1);
    ::_exit(127);
  }
  struct rusage usage {};
  int status = 0;
  while (::wait4(pid, &status, 0, &usage) < 0) {
    if (errno != EINTR) {
      run.start_errno = errno;
      return run;
    }
  }
  run.status = status;
  run.cpu_seconds = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                    1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  return run;
}

// The CPU limit of options (0: $FOPID_JIT_CPU_SECONDS, else the default), checked.
long compiler_cpu_limit(const Options& options) {
  long seconds = options.compiler_cpu_seconds;
  std::string source = "the JIT's CPU limit";
  if (seconds == 0) {
    const std::string text = env("FOPID_JIT_CPU_SECONDS");
    if (text.empty()) return kDefaultCompilerCpuSeconds;
    source = "FOPID_JIT_CPU_SECONDS";
    char* end = nullptr;
    errno = 0;
    const long long value = std::strtoll(text.c_str(), &end, 10);
    if (errno != 0 || end == text.c_str() || *end != '\0') {
      throw Error(Error::Kind::no_compiler,
                  source + " is '" + text + "', not a whole number of seconds");
    }
    seconds = value < 0 || value > kMaxCompilerCpuSeconds ? -1 : static_cast<long>(value);
  }
  if (seconds < 1 || seconds > kMaxCompilerCpuSeconds) {
    throw Error(
        Error::Kind::no_compiler,
        source + " must be in [1, " + std::to_string(kMaxCompilerCpuSeconds) + "] s of CPU time");
  }
  return seconds;
}

// Compiler identity for the key: canonical path, size and modification time.
std::string compiler_identity(const std::string& compiler) {
  struct stat st {};
  if (::stat(compiler.c_str(), &st) != 0 || !S_ISREG(st.st_mode) ||
      ::access(compiler.c_str(), X_OK) != 0) {
    throw Error(Error::Kind::no_compiler, "C++ compiler '" + compiler +
                                              "' not found or not executable (" +
                                              std::strerror(errno == 0 ? ENOENT : errno) + ")");
  }
  std::error_code ec;
  const std::filesystem::path canonical = std::filesystem::canonical(compiler, ec);
  std::ostringstream id;
  id << (ec ? compiler : canonical.string()) << " " << st.st_size << " " << st.st_mtime;
  return id.str();
}

}  // namespace

void* Library::symbol(const char* name) const {
  return handle ? ::dlsym(handle.get(), name) : nullptr;
}

std::filesystem::path default_cache_dir() {
  if (std::string d = env("FOPID_CACHE_DIR"); !d.empty()) return d;
  if (std::string d = env("XDG_CACHE_HOME"); !d.empty()) return std::filesystem::path(d) / "fopid";
  if (std::string d = env("HOME"); !d.empty()) {
    return std::filesystem::path(d) / ".cache" / "fopid";
  }
  return {};
}

std::string recorded_compiler() {
  return RDYN_JIT_RECORDED_COMPILER;
}

std::vector<std::string> compiler_flags() {
  return {"-std=c++20", "-O2", "-fPIC", "-fvisibility=hidden"};
}

std::string translation_unit(const std::string& header_text, const std::string& header_namespace) {
  // The namespace is spliced into code: only a plain identifier may pass.
  if (!is_valid_identifier(header_namespace)) {
    throw std::invalid_argument("JIT: the namespace of the header is not a valid identifier");
  }
  std::string tu = header_text;
  tu += R"(
// C ABI of the fopid JIT (rdyn/jit.hpp), over the functions above for double.
#define FOPID_JIT_EXPORT extern "C" __attribute__((visibility("default")))
namespace m = ::)" +
        header_namespace +
        R"(;
FOPID_JIT_EXPORT int fopid_jit_abi_version() { return 1; }
FOPID_JIT_EXPORT int fopid_jit_dof() { return m::kDof; }
FOPID_JIT_EXPORT const char* const* fopid_jit_joint_names() { return m::kJointNames; }
FOPID_JIT_EXPORT const double* fopid_jit_position_lower() { return m::kPositionLower; }
FOPID_JIT_EXPORT const double* fopid_jit_position_upper() { return m::kPositionUpper; }
FOPID_JIT_EXPORT const double* fopid_jit_velocity_limit() { return m::kVelocityLimit; }
FOPID_JIT_EXPORT const double* fopid_jit_effort_limit() { return m::kEffortLimit; }
FOPID_JIT_EXPORT const double* fopid_jit_damping() { return m::kDamping; }
FOPID_JIT_EXPORT const double* fopid_jit_coulomb() { return m::kCoulomb; }
FOPID_JIT_EXPORT void fopid_jit_mass_matrix_and_bias(const double* q, const double* qd, double* M,
                                                     double* b) {
  m::mass_matrix_and_bias(q, qd, M, b);
}
FOPID_JIT_EXPORT void fopid_jit_inverse_dynamics(const double* q, const double* qd,
                                                 const double* qdd, double* tau) {
  m::inverse_dynamics(q, qd, qdd, tau);
}
FOPID_JIT_EXPORT void fopid_jit_gravity(const double* q, double* g) { m::gravity(q, g); }
FOPID_JIT_EXPORT void fopid_jit_coriolis_matrix(const double* q, const double* qd, double* C) {
  m::coriolis_matrix(q, qd, C);
}
)";
  static_assert(kAbiVersion == 1, "update fopid_jit_abi_version in translation_unit()");
  return tu;
}

std::string generate_jit_header(const Chain& chain, const std::string& urdf_sha256) {
  GeneratorOptions options;
  options.name = kNamespace;
  options.source_file_name = "(fopid jit)";
  options.source_sha256 = urdf_sha256;
  return generate_header(chain, options).text;
}

Library load(const Chain& chain, const std::string& urdf_sha256, const Options& options) {
  const std::string header = generate_jit_header(chain, urdf_sha256);
  return load_translation_unit(translation_unit(header), sha256_hex(header), chain.dof(), options);
}

Library load_translation_unit(const std::string& tu, const std::string& header_sha256, int dof,
                              const Options& options) {
  std::string compiler = options.compiler;
  if (compiler.empty()) compiler = env("FOPID_JIT_COMPILER");
  if (compiler.empty()) compiler = recorded_compiler();
  const std::vector<std::string> flags = compiler_flags();
  std::ostringstream key_text;
  key_text << "fopid-jit abi " << kAbiVersion << "\ngenerator " << kGeneratorVersion
           << "\ncompiler " << compiler_identity(compiler) << "\nflags";
  for (const std::string& f : flags) key_text << " " << f;
  key_text << "\nlink -shared\n" << tu;
  for (const ExtraSource& x : options.extra_sources) {
    key_text << "\nsource of " << x.text.size() << " bytes, flags";
    for (const std::string& f : x.flags) key_text << " " << f;
    key_text << "\n" << x.text;
  }
  for (const std::string& name : options.extra_symbols) key_text << "\nsymbol " << name;
  const std::string key = sha256_hex(key_text.str());

  std::filesystem::path dir = options.cache_dir.empty() ? default_cache_dir() : options.cache_dir;
  if (dir.empty()) {
    throw Error(Error::Kind::no_cache,
                "no JIT cache folder (set FOPID_CACHE_DIR, XDG_CACHE_HOME or HOME)");
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    throw Error(Error::Kind::no_cache,
                dir.string() + ": cannot create the JIT cache folder: " + ec.message());
  }
  const std::filesystem::path so = dir / (key + ".so");
  const std::filesystem::path marker = dir / (key + ".sha256");
  const std::filesystem::path log = dir / (key + ".log");

  Library lib;
  lib.path = so;
  lib.header_sha256 = header_sha256;

  // Cache hit: both files, checksum agrees, loads.
  if (std::filesystem::exists(so, ec) && std::filesystem::exists(marker, ec)) {
    std::string why;
    try {
      if (sha256_hex(read_file(so)) == trim(read_file(marker))) {
        lib.handle = open_library(so.string(), options.extra_symbols, why);
      } else {
        why = "checksum mismatch";
      }
    } catch (const std::exception& e) {
      why = e.what();
    }
    if (lib.handle) {
      lib.cached = true;
      return lib;
    }
    if (options.notes != nullptr) {
      *options.notes << "note: JIT cache entry " << so.string() << " is unusable (" << why
                     << "); rebuilding it\n";
    }
  }

  // Miss: compile every source to an object in the cache folder (all at once, one compiler each),
  // link, load, rename into place. (The CPU limit is read here: a cache hit does not need it.)
  const long cpu_limit = compiler_cpu_limit(options);
  remove_stale_temporaries(dir);
  std::vector<std::pair<const std::string*, const std::vector<std::string>*>> sources;
  const std::vector<std::string> no_flags;
  sources.emplace_back(&tu, &no_flags);
  for (const ExtraSource& x : options.extra_sources) sources.emplace_back(&x.text, &x.flags);
  const std::size_t parts = sources.size();
  std::vector<Temporary> srcs(parts), objs(parts), logs(parts);
  Temporary out;
  Temporary log_tmp;
  auto cleanup = [&] {
    auto drop = [](Temporary& t) {
      if (t.fd >= 0) ::close(t.fd);
      t.fd = -1;
      if (!t.path.empty()) ::unlink(t.path.c_str());
      t.path.clear();
    };
    for (std::vector<Temporary>* v : {&srcs, &objs, &logs}) {
      for (Temporary& t : *v) drop(t);
    }
    drop(out);
    drop(log_tmp);
  };
  // The compiler's output (the failed parts' logs, in source order) into `<key>.log`.
  auto keep_log = [&](const std::vector<std::size_t>& failed) {
    std::string text;
    for (std::size_t i : failed) text += read_file(logs[i].path);
    if (!log_tmp.path.empty()) text += read_file(log_tmp.path);
    write_file_atomically(log, text);
  };
  try {
    for (std::size_t i = 0; i < parts; ++i) {
      srcs[i] = make_temporary(dir, ".cpp");
      write_all(srcs[i].fd, *sources[i].first, srcs[i].path);
      ::close(srcs[i].fd);
      srcs[i].fd = -1;
      objs[i] = make_temporary(dir, ".o");
      ::close(objs[i].fd);
      objs[i].fd = -1;
      logs[i] = make_temporary(dir, ".log");
    }
    out = make_temporary(dir, ".so");
    ::close(out.fd);
    out.fd = -1;

    if (options.notes != nullptr) {
      *options.notes << "note: compiling the generated dynamics (" << dof
                     << " DoF) into the JIT cache " << dir.string()
                     << " (once per model and compiler)\n";
      options.notes->flush();
    }
    // Status of one compiler run: -1 (errno) if it did not start, else the wait status.
    auto failed_run = [](int status) {
      return status < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0;
    };
    auto not_run = [](int status) {
      return status < 0 || (WIFEXITED(status) && WEXITSTATUS(status) == 127);
    };
    std::vector<std::future<CompilerRun>> runs;
    for (std::size_t i = 0; i < parts; ++i) {
      std::vector<std::string> args{compiler};
      args.insert(args.end(), flags.begin(), flags.end());
      args.insert(args.end(), sources[i].second->begin(), sources[i].second->end());
      args.insert(args.end(), {"-c", "-o", objs[i].path, srcs[i].path});
      runs.push_back(
          std::async(std::launch::async, [args = std::move(args), fd = logs[i].fd, cpu_limit] {
            return run_compiler(args, fd, cpu_limit);
          }));
    }
    std::vector<int> statuses(parts);
    int start_errno = 0;
    bool out_of_cpu = false;  // some compiler process reached the CPU limit
    for (std::size_t i = 0; i < parts; ++i) {
      const CompilerRun run = runs[i].get();
      statuses[i] = run.status;
      if (run.status < 0 && start_errno == 0) start_errno = run.start_errno;
      if (run.status >= 0 && failed_run(run.status) &&
          run.cpu_seconds >= static_cast<double>(cpu_limit) - 0.5) {
        out_of_cpu = true;
      }
    }
    std::vector<std::size_t> failed;
    for (std::size_t i = 0; i < parts; ++i) {
      if (failed_run(statuses[i])) failed.push_back(i);
    }
    int status = 0;
    if (failed.empty()) {  // link
      log_tmp = make_temporary(dir, ".log");
      std::vector<std::string> args{compiler, "-shared", "-o", out.path};
      for (const Temporary& o : objs) args.push_back(o.path);
      const CompilerRun run = run_compiler(args, log_tmp.fd, cpu_limit);
      status = run.status;
      if (status < 0) start_errno = run.start_errno;
      if (status >= 0 && failed_run(status) &&
          run.cpu_seconds >= static_cast<double>(cpu_limit) - 0.5) {
        out_of_cpu = true;
      }
    }
    if (status < 0 || (!failed.empty() && statuses[failed.front()] < 0)) {
      throw Error(Error::Kind::no_compiler,
                  "cannot run the C++ compiler '" + compiler + "': " + std::strerror(start_errno));
    }
    if (!failed.empty() || failed_run(status)) {
      const bool exec_failed = failed.empty() ? not_run(status) : not_run(statuses[failed.front()]);
      keep_log(failed);
      cleanup();
      if (exec_failed) {
        throw Error(Error::Kind::no_compiler,
                    "the C++ compiler '" + compiler + "' could not be run; see " + log.string(),
                    log);
      }
      if (out_of_cpu) {
        throw Error(Error::Kind::compile_failed,
                    "the C++ compiler '" + compiler + "' was stopped at its CPU time limit of " +
                        std::to_string(cpu_limit) +
                        " s on the generated dynamics (FOPID_JIT_CPU_SECONDS sets it); its "
                        "output is in " +
                        log.string(),
                    log);
      }
      throw Error(Error::Kind::compile_failed,
                  "the C++ compiler '" + compiler +
                      "' failed on the generated dynamics; its "
                      "output is in " +
                      log.string(),
                  log);
    }
    std::string why;
    lib.handle = open_library(out.path, options.extra_symbols, why);
    if (!lib.handle) {
      throw Error(Error::Kind::load_failed, "the JIT-compiled dynamics do not load: " + why);
    }
    const std::string so_sha = sha256_hex(read_file(out.path));
    if (std::rename(out.path.c_str(), so.c_str()) != 0) {
      throw Error(Error::Kind::no_cache,
                  so.string() + ": rename into the JIT cache failed: " + std::strerror(errno));
    }
    out.path.clear();
    write_file_atomically(marker, so_sha + "\n");
  } catch (const Error&) {
    cleanup();
    throw;
  } catch (const std::exception& e) {
    cleanup();
    throw Error(Error::Kind::no_cache, e.what());
  }
  cleanup();
  return lib;
}

}  // namespace rdyn::jit
