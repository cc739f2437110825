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

// The form the lanes run one term in, when every joint's operator is the same plain one (one
// order for all joints: a bank builds equal orders once and copies them), else nullopt.
std::optional<detail::TermForm> term_form(const std::vector<FractionalOperator>& ops,
                                          const JointVector& orders) {
  if (ops.empty()) return std::nullopt;
  for (std::size_t i = 0; i < ops.size(); ++i) {
    if (ops[i].spec().order != ops.front().spec().order) return std::nullopt;
    if (orders(static_cast<Eigen::Index>(i)) != orders(0)) return std::nullopt;
  }
  const FractionalOperator& op = ops.front();
  if (op.bare_soe() != nullptr) return detail::TermForm::kSoe;
  if (op.bare<TrapezoidIntegrator>() != nullptr) return detail::TermForm::kTrapezoid;
  if (op.bare<Identity>() != nullptr) return detail::TermForm::kIdentity;
  return std::nullopt;
}

// The lane job of a batch_supported candidate.
detail::LaneJob lane_job(const Gains& gains, const OperatorBank& bank) {
  detail::LaneJob job{&gains, &bank};
  job.integral = *term_form(bank.integrals(), gains.lambda);
  job.derivative = *term_form(bank.derivatives(), gains.mu);
  if (job.integral == detail::TermForm::kTrapezoid) {
    job.integral_step = bank.integrals().front().bare<TrapezoidIntegrator>()->step_size();
  }
  return job;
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
  std::vector<bool> done;
  int active;

  JointVector lane(const double* x, int l) const {
    JointVector v(n);
    for (int i = 0; i < n; ++i) v(i) = x[i * w + l];
    return v;
  }
};

LaneBook::LaneBook(const Scenario& sc, const SimulationOptions& options, int lanes,
                   SimulationResult* out)
    : impl_(new Impl{sc, lanes, sc.dof(),
                     options.decimation > 0 ? options.decimation : sc.output_decimation,
                     options.record, out, std::vector<bool>(lanes, false), lanes}) {
  for (int l = 0; l < lanes; ++l) out[l] = SimulationResult{};
}

LaneBook::~LaneBook() = default;

int LaneBook::active() const {
  return impl_->active;
}

bool LaneBook::done(int lane) const {
  return impl_->done[lane];
}

void LaneBook::finish(int lane, double end_time, const char* reason, const LaneMetrics& a) {
  Impl& m = *impl_;
  if (m.done[lane]) return;
  m.done[lane] = true;
  --m.active;
  // MetricsAccumulator::finish on the lane's accumulators (metrics.cpp: the same rules).
  const int n = m.n;
  const bool diverged = reason != nullptr;
  Metrics& out = m.out[lane].metrics;
  out = Metrics{};
  out.itae = a.itae;
  out.iae = a.iae;
  out.ise = a.ise;
  out.itse = a.itse;
  out.energy = a.energy;
  for (JointVector* v : {&out.max_abs_error, &out.settling_time, &out.peak_torque_commanded,
                         &out.peak_torque_applied, &out.saturated_time, &out.torque_excess}) {
    v->resize(n);
  }
  out.settled.assign(n, true);
  const double h = m.sc.control_period;
  for (int i = 0; i < n; ++i) {
    out.max_abs_error(i) = a.max_abs_error[i];
    out.peak_torque_commanded(i) = a.peak_commanded[i];
    out.peak_torque_applied(i) = a.peak_applied[i];
    out.saturated_time(i) = a.saturated_time[i];
    out.torque_excess(i) = a.torque_excess[i];
    if (a.outside_now[i] != 0.0 || diverged) {
      out.settled[i] = false;
      out.settling_time(i) = end_time;
    } else {
      out.settling_time(i) = a.last_outside[i] < 0.0 ? 0.0 : a.last_outside[i] + h;
    }
  }
  out.diverged = diverged;
  out.divergence_reason = diverged ? reason : "";
  out.divergence_time = diverged ? end_time : 0.0;
  out.cost = diverged
                 ? m.sc.divergence.penalty * (2.0 - std::clamp(end_time / m.sc.horizon, 0.0, 1.0))
                 : out.itae;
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
                            m.lane(tau_cmd, l), m.lane(tau, l), m.lane(qm, l),
                            m.lane(qd, l)});  // a lane's velocity is measured clean
  }
}

void LaneBook::plant_done(long k) {
  Impl& m = *impl_;
  for (int l = 0; l < m.w; ++l) {
    if (!m.done[l]) m.out[l].steps = k + 1;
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

int default_batch_lanes() {
  return simd_lanes(supported_simd_archs().back());
}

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
  // Anti-windup and a differentiated velocity measurement are the scalar loop's alone (yet).
  if (sc.anti_windup.method != AntiWindupMethod::kNone) return false;
  for (const SensorNoise& s : sc.noise) {
    if (s.velocity != VelocityMeasurement::kClean) return false;
  }
  return bank.matches(gains, sc.operators) && term_form(bank.integrals(), gains.lambda) &&
         term_form(bank.derivatives(), gains.mu);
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
  // Candidates for the lanes, by the forms of their two terms (a group runs one form per
  // term): key 3 · integral + derivative.
  constexpr int kForms = 3;
  std::vector<std::size_t> lane_jobs[kForms * kForms];
  std::vector<detail::LaneJob> lane_of(n);
  for (std::size_t i = 0; i < n; ++i) {
    const OperatorBank* b = options.operators.empty() ? nullptr : options.operators[i];
    if (b == nullptr || !b->matches(gains[i], sc.operators)) {
      own[i].emplace(OperatorBank::build(gains[i], sc.operators));
      b = &*own[i];
    }
    banks[i] = b;
    if (arch && batch_supported(sc, gains[i], *b)) {
      lane_of[i] = lane_job(gains[i], *b);
      lane_jobs[kForms * static_cast<int>(lane_of[i].integral) +
                static_cast<int>(lane_of[i].derivative)]
          .push_back(i);
    } else {
      sim.operators = b;
      results[i] = simulate(sc, gains[i], sim);
    }
  }
  if (!arch) return results;
  const std::size_t w = static_cast<std::size_t>(lanes);
  std::vector<detail::LaneJob> jobs(w);
  std::vector<SimulationResult> out(w);
  for (const std::vector<std::size_t>& form : lane_jobs) {
    for (std::size_t start = 0; start < form.size(); start += w) {
      const std::size_t count = std::min(w, form.size() - start);
      if (count == 1) {  // a last single candidate: the scalar loop
        const std::size_t i = form[start];
        sim.operators = banks[i];
        results[i] = simulate(sc, gains[i], sim);
        break;
      }
      // A last partial group runs on the narrowest set that holds it, repeating its first
      // candidate in the spare lanes (their results dropped).
      SimdArch group_arch = *arch;
      for (auto it = archs.rbegin(); it != archs.rend(); ++it) {
        if (simd_lanes(*it) >= static_cast<int>(count) && simd_lanes(*it) <= lanes)
          group_arch = *it;
      }
      for (std::size_t l = 0; l < static_cast<std::size_t>(simd_lanes(group_arch)); ++l) {
        jobs[l] = lane_of[form[start + (l < count ? l : 0)]];
      }
      sim.operators = nullptr;
      run_lanes(group_arch, sc, jobs.data(), sim, out.data());
      for (std::size_t l = 0; l < count; ++l) results[form[start + l]] = std::move(out[l]);
    }
  }
  return results;
}

}  // namespace fopid
