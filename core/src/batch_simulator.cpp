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
  if (op.bare<BackwardDifference>() != nullptr) return detail::TermForm::kDifference;
  if (op.bare<IirCascade>() != nullptr) return detail::TermForm::kIir;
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
  if (job.derivative == detail::TermForm::kDifference) {
    job.derivative_step = bank.derivatives().front().bare<BackwardDifference>()->step_size();
  }
  return job;
}

bool run_lanes(SimdArch arch, const Scenario& sc, const detail::LaneGroup& group,
               const SimulationOptions& options) {
  switch (arch) {
    case SimdArch::kSse2:
      return detail::run_batch_sse2(sc, group, options);
    case SimdArch::kAvx2:
      return detail::run_batch_avx2(sc, group, options);
    case SimdArch::kAvx512:
      return detail::run_batch_avx512(sc, group, options);
  }
  return false;
}

// The narrowest of `archs` (narrowest first) that holds `count` lanes and is at most `widest`
// lanes wide (count <= widest, which one of them is).
SimdArch narrowest_holding(const std::vector<SimdArch>& archs, std::size_t count, int widest) {
  for (SimdArch a : archs) {
    if (simd_lanes(a) >= static_cast<int>(count) && simd_lanes(a) <= widest) return a;
  }
  throw std::logic_error("narrowest_holding: no instruction set holds the lanes");
}

// The width of the widest of `archs` narrower than `arch` (0: none).
int next_narrower(const std::vector<SimdArch>& archs, SimdArch arch) {
  int width = 0;
  for (SimdArch a : archs) {
    if (simd_lanes(a) < simd_lanes(arch)) width = std::max(width, simd_lanes(a));
  }
  return width;
}

// The doubles of state per channel that a lane's term carries in TermCarry::z: the soe modes,
// the IIR cascade's four per section; none for the integer PID's operators.
std::size_t carried_state(detail::TermForm form, const std::vector<FractionalOperator>& ops) {
  switch (form) {
    case detail::TermForm::kSoe:
      return ops.front().bare_soe()->modes();
    case detail::TermForm::kIir:
      return detail::kIirStatePerSection * ops.front().bare<IirCascade>()->sections();
    case detail::TermForm::kTrapezoid:
    case detail::TermForm::kIdentity:
    case detail::TermForm::kDifference:
      return 0;
  }
  return 0;
}

// One group of 2 to `widest` candidates through the lane loops, on the narrowest set that holds
// them. Whenever at most the next narrower set's width of lanes still runs, the loop stops and
// the running lanes go on together on the narrowest set that holds them (compaction): a
// diverged lane then stops costing. Lanes beyond the candidates repeat the first running one
// (padding: ended from the start, results dropped). Every lane performs the same operations
// whatever group it is in, so compaction leaves the results as they were up to the
// instruction sets' sin and cos (docs/simulator.md, "Batched simulation").
void run_group(const Scenario& sc, const std::vector<SimdArch>& archs, int widest,
               const std::vector<const detail::LaneJob*>& jobs,
               const std::vector<SimulationResult*>& results, const SimulationOptions& options,
               BatchStats* stats) {
  const std::size_t count = jobs.size();
  const std::size_t channels = static_cast<std::size_t>(sc.dof());
  // The candidates' loop states, for the moves (count <= widest <= kMaxLanes); the soe and IIR
  // states of each term in z.
  detail::LaneCarry carry[detail::kMaxLanes];
  std::vector<std::size_t> z_at(count);
  std::size_t z_size = 0;
  for (std::size_t c = 0; c < count; ++c) {
    z_at[c] = z_size;
    z_size += channels * (carried_state(jobs[c]->integral, jobs[c]->bank->integrals()) +
                          carried_state(jobs[c]->derivative, jobs[c]->bank->derivatives()));
  }
  std::vector<double> z(z_size);
  for (std::size_t c = 0; c < count; ++c) {
    carry[c].integral.z = z.data() + z_at[c];
    carry[c].derivative.z = carry[c].integral.z +
                            channels * carried_state(jobs[c]->integral, jobs[c]->bank->integrals());
  }
  NoiseGenerator noise(sc.noise, sc.dof(), sc.control_period, sc.seed);
  detail::VelocityFilters velocity;
  const VelocitySensor sensor(sc.noise, sc.dof(), sc.control_period);
  for (const VelocitySensor::Filter& f : sensor.filters()) {
    velocity.joint[velocity.count] = f.joint;
    velocity.alpha[velocity.count++] = f.alpha;
  }
  velocity.h = sensor.control_period();
  detail::GroupCarry at;
  std::vector<std::size_t> running(count);  // the candidates in the lanes
  for (std::size_t c = 0; c < count; ++c) running[c] = c;
  SimdArch arch = narrowest_holding(archs, count, widest);
  if (stats != nullptr) ++stats->groups;
  for (;;) {
    const std::size_t w = static_cast<std::size_t>(simd_lanes(arch));
    detail::LaneJob lane_jobs[detail::kMaxLanes];
    SimulationResult* out[detail::kMaxLanes];
    detail::LaneCarry* lane_carry[detail::kMaxLanes];
    for (std::size_t l = 0; l < w; ++l) {
      const bool padding = l >= running.size();
      const std::size_t c = running[padding ? 0 : l];
      lane_jobs[l] = *jobs[c];
      out[l] = padding ? nullptr : results[c];
      lane_carry[l] = &carry[c];
    }
    const long first_step = at.k;
    const bool compacted = run_lanes(
        arch, sc, {lane_jobs, out, lane_carry, &at, &noise, &velocity, next_narrower(archs, arch)},
        options);
    if (stats != nullptr) {
      // Lanes × control steps begun (the last one whole: the loop ended in it).
      stats->lane_steps += static_cast<long>(w) * (at.k - first_step + (compacted ? 0 : 1));
    }
    if (!compacted) return;
    std::erase_if(running, [&](std::size_t c) { return !carry[c].running; });
    arch = narrowest_holding(archs, running.size(), static_cast<int>(w));
    if (stats != nullptr) ++stats->compactions;
  }
}

}  // namespace

namespace detail {

struct LaneBook::Impl {
  const Scenario& sc;
  int w, n, decimation;
  bool record;
  SimulationResult* const* out;  // per lane; null: padding
  std::vector<bool> done;
  int active;

  JointVector lane(const double* x, int l) const {
    JointVector v(n);
    for (int i = 0; i < n; ++i) v(i) = x[i * w + l];
    return v;
  }
};

LaneBook::LaneBook(const Scenario& sc, const SimulationOptions& options, int lanes,
                   SimulationResult* const* out)
    : impl_(new Impl{sc, lanes, sc.dof(),
                     options.decimation > 0 ? options.decimation : sc.output_decimation,
                     options.record, out, std::vector<bool>(lanes, false), 0}) {
  for (int l = 0; l < lanes; ++l) {
    impl_->done[l] = out[l] == nullptr;  // padding
    impl_->active += !impl_->done[l];
  }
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
  Metrics& out = m.out[lane]->metrics;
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
                   const double* e, const double* tau_cmd, const double* tau, const double* qm,
                   const double* qdm) {
  Impl& m = *impl_;
  if (!m.record || k % m.decimation != 0) return;
  JointVector desired(m.n);
  for (int i = 0; i < m.n; ++i) desired(i) = q_desired[i];
  for (int l = 0; l < m.w; ++l) {
    if (m.done[l]) continue;
    m.out[l]->log.push_back({t, m.lane(q, l), m.lane(qd, l), desired, m.lane(e, l),
                             m.lane(tau_cmd, l), m.lane(tau, l), m.lane(qm, l), m.lane(qdm, l)});
  }
}

void LaneBook::plant_done(long k) {
  Impl& m = *impl_;
  for (int l = 0; l < m.w; ++l) {
    if (!m.done[l]) m.out[l]->steps = k + 1;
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
  if (sc.dof() > kMaxDof || gains.dof() != sc.dof()) return false;
  bool seen[kMaxDof] = {};
  for (const SensorNoise& s : sc.noise) {
    for (int j : s.joints) {
      if (j < 0 || j >= kMaxDof || seen[j]) return false;
      seen[j] = true;
    }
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
  if (options.stats != nullptr) *options.stats = BatchStats{};
  SimulationOptions sim;
  sim.record = options.record;
  sim.decimation = options.decimation;

  const std::size_t n = gains.size();
  std::vector<SimulationResult> results(n);
  // Banks: the caller's when they match, else built here (once per candidate).
  std::vector<std::optional<OperatorBank>> own(n);
  std::vector<const OperatorBank*> banks(n, nullptr);
  // Candidates for the lanes, by the forms of their two terms (a group runs one form per
  // term): key kForms · integral + derivative.
  constexpr int kForms = detail::kTermForms;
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
  for (const std::vector<std::size_t>& form : lane_jobs) {
    for (std::size_t start = 0; start < form.size(); start += w) {
      const std::size_t count = std::min(w, form.size() - start);
      if (count == 1) {  // a last single candidate: the scalar loop
        const std::size_t i = form[start];
        sim.operators = banks[i];
        results[i] = simulate(sc, gains[i], sim);
        break;
      }
      std::vector<const detail::LaneJob*> jobs(count);
      std::vector<SimulationResult*> out(count);
      for (std::size_t l = 0; l < count; ++l) {
        jobs[l] = &lane_of[form[start + l]];
        out[l] = &results[form[start + l]];
      }
      sim.operators = nullptr;
      run_group(sc, archs, lanes, jobs, out, sim, options.stats);
    }
  }
  return results;
}

}  // namespace fopid
