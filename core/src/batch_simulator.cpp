// Batched simulation: coverage, instruction-set dispatch, lane grouping (see
// fopid/batch_simulator.hpp). Compiled for the x86-64 baseline; the lane loops live in
// batch_simulator_<arch>.cpp.
#include "fopid/batch_simulator.hpp"

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <stdexcept>

#include "batch_lanes.hpp"
#include "plant.hpp"

namespace fopid {

namespace {

constexpr std::pair<SimdArch, std::string_view> kArchNames[] = {
    {SimdArch::kSse2, "sse2"}, {SimdArch::kAvx2, "avx2"}, {SimdArch::kAvx512, "avx512"}};

bool cpu_runs(SimdArch arch) {
  switch (arch) {
    case SimdArch::kSse2:
      return true;  // x86-64 baseline
    case SimdArch::kAvx2:
      return __builtin_cpu_supports("avx2");
    case SimdArch::kAvx512:
      return __builtin_cpu_supports("avx512f");
  }
  return false;
}

// One order for all joints, a plain soe quadrature (what FopidLaw runs as a SoeQuadratureBatch:
// the recursion the lanes reproduce).
bool shared_soe(const std::vector<FractionalOperator>& ops, const JointVector& orders) {
  if (ops.empty() || ops.front().bare_soe() == nullptr) return false;
  for (std::size_t i = 0; i < ops.size(); ++i) {
    if (ops[i].spec().order != ops.front().spec().order) return false;
    if (orders(static_cast<Eigen::Index>(i)) != orders(0)) return false;
  }
  return true;
}

void run_lanes(SimdArch arch, const Scenario& sc, const detail::LaneJob* jobs,
               const SimulationOptions& options, SimulationResult* out) {
  switch (arch) {
    case SimdArch::kSse2:
      return detail::run_batch_sse2(sc, jobs, options, out);
    case SimdArch::kAvx2:
      return detail::run_batch_avx2(sc, jobs, options, out);
    case SimdArch::kAvx512:
      return detail::run_batch_avx512(sc, jobs, options, out);
  }
}

}  // namespace

namespace detail {

struct LaneBook::Impl {
  const Scenario& sc;
  int w, n, decimation;
  bool record;
  SimulationResult* out;
  std::vector<MetricsAccumulator> metrics;
  std::vector<bool> done;
  int active;
  std::vector<JointVector> q, qd, e;

  void unpack(const double* x, std::vector<JointVector>& dst) const {
    for (int l = 0; l < w; ++l) {
      for (int i = 0; i < n; ++i) dst[l](i) = x[i * w + l];
    }
  }
  JointVector lane(const double* x, int l) const {
    JointVector v(n);
    for (int i = 0; i < n; ++i) v(i) = x[i * w + l];
    return v;
  }
  void finish(int l, double t, const char* reason) {
    out[l].metrics = metrics[l].finish(t, sc.horizon, reason != nullptr, reason ? reason : "",
                                       sc.divergence.penalty);
    done[l] = true;
    --active;
  }
};

LaneBook::LaneBook(const Scenario& sc, const SimulationOptions& options, int lanes,
                   SimulationResult* out)
    : impl_(new Impl{sc,
                     lanes,
                     sc.dof(),
                     options.decimation > 0 ? options.decimation : sc.output_decimation,
                     options.record,
                     out,
                     std::vector<MetricsAccumulator>(
                         lanes, MetricsAccumulator(detail::settling_band(sc.reference),
                                                   sc.effort_limit, sc.control_period)),
                     std::vector<bool>(lanes, false),
                     lanes,
                     std::vector<JointVector>(lanes, JointVector::Zero(sc.dof())),
                     std::vector<JointVector>(lanes, JointVector::Zero(sc.dof())),
                     std::vector<JointVector>(lanes, JointVector::Zero(sc.dof()))}) {
  for (int l = 0; l < lanes; ++l) out[l] = SimulationResult{};
}

LaneBook::~LaneBook() = default;

int LaneBook::active() const { return impl_->active; }

void LaneBook::check_state(double t, const double* q, const double* qd, const double* e) {
  Impl& m = *impl_;
  m.unpack(q, m.q);
  m.unpack(qd, m.qd);
  m.unpack(e, m.e);
  for (int l = 0; l < m.w; ++l) {
    if (m.done[l]) continue;
    if (!m.q[l].allFinite() || !m.qd[l].allFinite()) {
      m.finish(l, t, "state not finite");
    } else if (m.e[l].cwiseAbs().maxCoeff() > m.sc.divergence.error_bound) {
      m.finish(l, t, "|e| above the divergence bound");
    } else {
      m.metrics[l].add_error(t, m.e[l]);
    }
  }
}

void LaneBook::log(long k, double t, const double* q, const double* qd, const double* q_desired,
                   const double* e, const double* tau_cmd, const double* tau, const double* qm) {
  Impl& m = *impl_;
  if (!m.record || k % m.decimation != 0) return;
  JointVector desired(m.n);
  for (int i = 0; i < m.n; ++i) desired(i) = q_desired[i];
  for (int l = 0; l < m.w; ++l) {
    if (m.done[l]) continue;
    m.out[l].log.push_back({t, m.lane(q, l), m.lane(qd, l), desired, m.lane(e, l),
                            m.lane(tau_cmd, l), m.lane(tau, l), m.lane(qm, l)});
  }
}

void LaneBook::finish_all(double t) {
  for (int l = 0; l < impl_->w; ++l) {
    if (!impl_->done[l]) impl_->finish(l, t, nullptr);
  }
}

void LaneBook::add_step(double t, const double* tau_cmd, const double* tau, const double* qd) {
  Impl& m = *impl_;
  for (int l = 0; l < m.w; ++l) {
    if (m.done[l]) continue;
    const JointVector c = m.lane(tau_cmd, l);
    m.metrics[l].add_step(c, m.lane(tau, l), m.lane(qd, l));
    if (!c.allFinite()) m.finish(l, t, "commanded torque not finite");
  }
}

void LaneBook::plant_done(long k, double t, const double* failed) {
  Impl& m = *impl_;
  for (int l = 0; l < m.w; ++l) {
    if (m.done[l]) continue;
    m.out[l].steps = k + 1;
    if (failed[l] != 0.0) m.finish(l, t, "plant mass matrix not positive definite");
  }
}

}  // namespace detail

std::string_view to_string(SimdArch arch) {
  for (const auto& [a, name] : kArchNames) {
    if (a == arch) return name;
  }
  throw std::invalid_argument("SimdArch: not an enumerator");
}

std::optional<SimdArch> parse_simd_arch(std::string_view name) {
  for (const auto& [a, n] : kArchNames) {
    if (n == name) return a;
  }
  return std::nullopt;
}

std::vector<SimdArch> supported_simd_archs() {
  std::optional<SimdArch> cap;
  if (const char* env = std::getenv("FOPID_SIMD"); env != nullptr && *env != '\0') {
    cap = parse_simd_arch(env);
    if (!cap) {
      throw std::invalid_argument(std::string("FOPID_SIMD: unknown instruction set '") + env +
                                  "' (expected sse2, avx2 or avx512)");
    }
  }
  std::vector<SimdArch> out;
  for (const auto& [a, name] : kArchNames) {
    if (cpu_runs(a) && (!cap || simd_lanes(a) <= simd_lanes(*cap))) out.push_back(a);
  }
  return out;
}

int default_batch_lanes() { return simd_lanes(supported_simd_archs().back()); }

bool batch_supported(const Scenario& sc, const Gains& gains, const OperatorBank& bank) {
  if (sc.dof() != 6 || gains.dof() != 6) return false;
  bool seen[kMaxDof] = {};
  for (const SensorNoise& s : sc.noise) {
    for (int j : s.joints) {
      if (j < 0 || j >= kMaxDof || seen[j]) return false;
      seen[j] = true;
    }
  }
  if (sc.operators.derivative_input != DerivativeInput::kVelocity) return false;
  return bank.matches(gains, sc.operators) && shared_soe(bank.integrals(), gains.lambda) &&
         shared_soe(bank.derivatives(), gains.mu);
}

std::vector<SimulationResult> simulate_batch(const Scenario& sc, std::span<const Gains> gains,
                                             const BatchOptions& options) {
  validate(sc);
  for (const Gains& g : gains) validate(g, sc.dof());
  if (options.decimation < 0) throw std::invalid_argument("decimation: must be >= 0");
  if (!options.operators.empty() && options.operators.size() != gains.size()) {
    throw std::invalid_argument("operators: one bank per candidate, got " +
                                std::to_string(options.operators.size()) + " for " +
                                std::to_string(gains.size()));
  }
  const std::vector<SimdArch> archs = supported_simd_archs();
  std::optional<SimdArch> arch;
  const int lanes = options.lanes == 0 ? simd_lanes(archs.back()) : options.lanes;
  for (SimdArch a : archs) {
    if (simd_lanes(a) == lanes) arch = a;
  }
  if (lanes != 1 && !arch) {
    throw std::invalid_argument("lanes: " + std::to_string(lanes) +
                                " is not 1 or the width of a supported instruction set");
  }
  SimulationOptions sim;
  sim.record = options.record;
  sim.decimation = options.decimation;

  const std::size_t n = gains.size();
  std::vector<SimulationResult> results(n);
  // Banks: the caller's when they match, else built here (once per candidate).
  std::vector<std::optional<OperatorBank>> own(n);
  std::vector<const OperatorBank*> banks(n, nullptr);
  std::vector<std::size_t> lane_jobs;  // candidates for the lanes
  for (std::size_t i = 0; i < n; ++i) {
    const OperatorBank* b = options.operators.empty() ? nullptr : options.operators[i];
    if (b == nullptr || !b->matches(gains[i], sc.operators)) {
      own[i].emplace(OperatorBank::build(gains[i], sc.operators));
      b = &*own[i];
    }
    banks[i] = b;
    if (arch && batch_supported(sc, gains[i], *b)) {
      lane_jobs.push_back(i);
    } else {
      sim.operators = b;
      results[i] = simulate(sc, gains[i], sim);
    }
  }
  if (!arch) return results;
  const std::size_t w = static_cast<std::size_t>(lanes);
  std::vector<detail::LaneJob> jobs(w);
  std::vector<SimulationResult> out(w);
  sim.operators = nullptr;
  for (std::size_t start = 0; start < lane_jobs.size(); start += w) {
    const std::size_t count = std::min(w, lane_jobs.size() - start);
    if (count == 1) {  // a last single candidate: the scalar loop
      const std::size_t i = lane_jobs[start];
      sim.operators = banks[i];
      results[i] = simulate(sc, gains[i], sim);
      break;
    }
    // A last partial group runs on the narrowest set that holds it, repeating its first
    // candidate in the spare lanes (their results dropped).
    SimdArch group_arch = *arch;
    for (auto it = archs.rbegin(); it != archs.rend(); ++it) {
      if (simd_lanes(*it) >= static_cast<int>(count) && simd_lanes(*it) <= lanes) group_arch = *it;
    }
    for (std::size_t l = 0; l < static_cast<std::size_t>(simd_lanes(group_arch)); ++l) {
      const std::size_t i = lane_jobs[start + (l < count ? l : 0)];
      jobs[l] = {&gains[i], banks[i]};
    }
    run_lanes(group_arch, sc, jobs.data(), sim, out.data());
    for (std::size_t l = 0; l < count; ++l) results[lane_jobs[start + l]] = std::move(out[l]);
  }
  return results;
}

}  // namespace fopid
