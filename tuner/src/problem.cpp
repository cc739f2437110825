// See fopid/tuner/problem.hpp.
#include "fopid/tuner/problem.hpp"

#include "cpu_time.hpp"
#include "fopid/batch_simulator.hpp"
#include "fopid/json.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <deque>
#include <iterator>
#include <map>
#include <mutex>
#include <stdexcept>

namespace fopid::tuner {

namespace {

// One table for both directions of the penalty names.
constexpr std::pair<Penalty, const char*> kPenaltyNames[] = {{Penalty::kExcess, "excess"},
                                                             {Penalty::kSaturatedTime, "time"},
                                                             {Penalty::kDeath, "death"},
                                                             {Penalty::kNone, "none"}};

// An Evaluation as the doubles of one job (evaluation_job_width): scalars, then the joint
// vectors one after another. Every evaluation goes through these, on one process or many, so
// the result is the same whichever process simulated it.
constexpr std::size_t kJobScalars = 15;
constexpr std::size_t kJobJointVectors = 7;

// The simulator's divergence reasons (simulator.cpp, batch_simulator_impl.hpp), sent by index;
// 0 = none, an unknown reason comes back as "diverged".
constexpr const char* kReasons[] = {"", "state not finite", "|e| above the divergence bound",
                                    "commanded torque not finite",
                                    "plant mass matrix not positive definite"};

using detail::thread_cpu_seconds;

void pack(const Evaluation& e, int dof, double* out) {
  const Metrics& m = e.metrics;
  double reason = m.divergence_reason.empty() ? 0.0 : -1.0;
  for (std::size_t k = 1; k < std::size(kReasons); ++k) {
    if (m.divergence_reason == kReasons[k]) reason = static_cast<double>(k);
  }
  const double scalars[kJobScalars] = {
      e.cost, e.itae, e.penalty,    e.excess, e.diverged ? 1.0 : 0.0, m.itae,
      m.iae,  m.ise,  m.itse,       m.energy, m.diverged ? 1.0 : 0.0, m.divergence_time,
      m.cost, reason, e.cpu_seconds};
  std::copy(std::begin(scalars), std::end(scalars), out);
  double* v = out + kJobScalars;
  const JointVector* vectors[] = {&m.max_abs_error,         &m.settling_time,
                                  &m.peak_torque_commanded, &m.peak_torque_applied,
                                  &m.saturated_time,        &m.torque_excess};
  for (const JointVector* x : vectors) {
    for (int i = 0; i < dof; ++i) *v++ = i < x->size() ? (*x)(i) : 0.0;
  }
  for (int i = 0; i < dof; ++i) {  // settled per joint, 1 or 0
    *v++ = static_cast<std::size_t>(i) < m.settled.size() && m.settled[i] ? 1.0 : 0.0;
  }
}

Evaluation unpack(const double* in, int dof) {
  Evaluation e;
  Metrics& m = e.metrics;
  e.cost = in[0];
  e.itae = in[1];
  e.penalty = in[2];
  e.excess = in[3];
  e.diverged = in[4] != 0.0;
  m.itae = in[5];
  m.iae = in[6];
  m.ise = in[7];
  m.itse = in[8];
  m.energy = in[9];
  m.diverged = in[10] != 0.0;
  m.divergence_time = in[11];
  m.cost = in[12];
  const double reason = in[13];
  e.cpu_seconds = in[14];
  const double* v = in + kJobScalars;
  for (JointVector* x : {&m.max_abs_error, &m.settling_time, &m.peak_torque_commanded,
                         &m.peak_torque_applied, &m.saturated_time, &m.torque_excess}) {
    x->resize(dof);
    for (int i = 0; i < dof; ++i) (*x)(i) = *v++;
  }
  m.settled.assign(static_cast<std::size_t>(dof), false);
  for (int i = 0; i < dof; ++i) m.settled[static_cast<std::size_t>(i)] = *v++ != 0.0;
  if (m.diverged) {
    const auto k = static_cast<std::ptrdiff_t>(reason);
    m.divergence_reason =
        k >= 1 && k < static_cast<std::ptrdiff_t>(std::size(kReasons)) ? kReasons[k] : "diverged";
  }
  return e;
}

// One scenario per plant the candidates are simulated on: the nominal scenario alone, or a copy
// per robust variant with that variant's plant (the controller keeps the nominal model).
std::vector<std::shared_ptr<const Scenario>> plant_scenarios(
    const std::shared_ptr<const Scenario>& scenario) {
  if (!scenario->robust.enabled()) return {scenario};
  std::vector<std::shared_ptr<const Scenario>> plants;
  for (const PlantVariant& v : scenario->robust.variants) {
    Scenario copy = *scenario;
    copy.robust = {};
    copy.plant = v.plant;
    copy.mismatch = v.mismatch;
    plants.push_back(std::make_shared<const Scenario>(std::move(copy)));
  }
  return plants;
}

}  // namespace

std::string to_string(Penalty penalty) {
  for (const auto& [p, name] : kPenaltyNames) {
    if (p == penalty) return name;
  }
  return "?";
}

std::optional<Penalty> parse_penalty(const std::string& name) {
  for (const auto& [p, n] : kPenaltyNames) {
    if (n == name) return p;
  }
  return std::nullopt;
}

// FIFO cache of operator banks keyed by the exact orders; banks are built outside the lock (two
// threads may build the same one; the first stored wins, both are identical).
class BankCache {
 public:
  explicit BankCache(std::size_t capacity) : capacity_(capacity) {}

  std::shared_ptr<const OperatorBank> get(const Gains& gains, const OperatorOptions& options) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& bank : banks_) {
        if (bank->matches(gains, options)) return bank;
      }
    }
    auto built = std::make_shared<const OperatorBank>(OperatorBank::build(gains, options));
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& bank : banks_) {
      if (bank->matches(gains, options)) return bank;
    }
    banks_.push_back(built);
    if (banks_.size() > capacity_) banks_.pop_front();
    return built;
  }

 private:
  std::size_t capacity_;
  std::mutex mutex_;
  std::deque<std::shared_ptr<const OperatorBank>> banks_;
};

// FIFO cache of evaluations keyed by the bits of a candidate's gains (TuningProblem::full):
// bits, not values, so that −0 and 0 or two NaNs are never taken for one another.
class EvaluationCache {
 public:
  using Key = std::array<std::uint64_t, 5>;

  explicit EvaluationCache(std::size_t capacity) : capacity_(capacity) {}

  static Key key_of(const std::array<double, 5>& gains) {
    Key key;
    for (std::size_t k = 0; k < 5; ++k) key[k] = std::bit_cast<std::uint64_t>(gains[k]);
    return key;
  }

  std::optional<Evaluation> find(const Key& key) {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = entries_.find(key);
    if (it == entries_.end()) return std::nullopt;
    return it->second;
  }

  bool holds(const Key& key) {
    const std::lock_guard<std::mutex> lock(mutex_);
    return entries_.count(key) != 0;
  }

  // Evaluations answered without a simulation of their own (from the cache, or a repeat within
  // one batch).
  void count_repeat() { repeats_.fetch_add(1, std::memory_order_relaxed); }
  std::uint64_t repeats() const { return repeats_.load(std::memory_order_relaxed); }

  void insert(const Key& key, const Evaluation& evaluation) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!entries_.emplace(key, evaluation).second) return;
    order_.push_back(key);
    if (order_.size() > capacity_) {
      entries_.erase(order_.front());
      order_.pop_front();
    }
  }

 private:
  std::size_t capacity_;
  std::mutex mutex_;
  std::map<Key, Evaluation> entries_;
  std::deque<Key> order_;  // insertion order, oldest first
  std::atomic<std::uint64_t> repeats_{0};
};

TuningProblem::TuningProblem(std::shared_ptr<const Scenario> scenario, ProblemOptions options)
    : scenario_(std::move(scenario)), options_(options) {
  if (!scenario_) throw std::invalid_argument("TuningProblem: no scenario");
  for (std::size_t k = 0; k < 5; ++k) {
    // lo < hi strictly: the refinement works in coordinates normalised by hi − lo.
    if (!(options_.lower[k] < options_.upper[k]) || !std::isfinite(options_.lower[k]) ||
        !std::isfinite(options_.upper[k]) || (k < 3 && options_.lower[k] < 0.0)) {
      throw std::invalid_argument("TuningProblem: bad bounds for parameter " + std::to_string(k));
    }
  }
  if (options_.lower[3] <= 0.0 || options_.lower[4] <= 0.0 || options_.upper[3] > 1.0 ||
      options_.upper[4] >= 2.0) {
    throw std::invalid_argument("TuningProblem: λ bounds must lie in (0, 1], μ bounds in (0, 2)");
  }
  if (options_.bank_cache_size > 0) cache_ = std::make_shared<BankCache>(options_.bank_cache_size);
  if (options_.evaluation_cache_size > 0) {
    evaluations_ = std::make_shared<EvaluationCache>(options_.evaluation_cache_size);
  }
  executor_ = options_.executor ? options_.executor : std::make_shared<const ThreadExecutor>(1);
  plants_ = plant_scenarios(scenario_);
}

std::uint64_t TuningProblem::repeats() const {
  return evaluations_ ? evaluations_->repeats() : 0;
}

std::size_t TuningProblem::uncached(const std::vector<pagmo::vector_double>& xs) const {
  if (!evaluations_) return xs.size();
  std::size_t count = 0;
  for (const pagmo::vector_double& x : xs) {
    if (!evaluations_->holds(EvaluationCache::key_of(full(x)))) ++count;
  }
  return count;
}

bool TuningProblem::robust() const {
  return scenario_->robust.enabled();
}

std::pair<pagmo::vector_double, pagmo::vector_double> TuningProblem::get_bounds() const {
  const std::size_t n = dimension();
  return {pagmo::vector_double(options_.lower.begin(), options_.lower.begin() + n),
          pagmo::vector_double(options_.upper.begin(), options_.upper.begin() + n)};
}

std::string TuningProblem::get_name() const {
  return options_.iopid ? "IOPID-CTC tuning (kp, ki, kd)" : "FOPID-CTC tuning (kp, ki, kd, λ, μ)";
}

std::array<double, 5> TuningProblem::full(const pagmo::vector_double& x) const {
  if (x.size() != dimension()) throw std::invalid_argument("TuningProblem: wrong dimension");
  std::array<double, 5> p{x[0], x[1], x[2], 1.0, 1.0};
  if (!options_.iopid) {
    p[3] = x[3];
    p[4] = x[4];
  }
  for (std::size_t k = 0; k < 3; ++k) p[k] = std::max(p[k], 0.0);
  p[3] = std::clamp(p[3], 1e-6, 1.0);
  p[4] = std::clamp(p[4], 1e-6, 2.0 - 1e-6);
  return p;
}

Gains TuningProblem::gains(const pagmo::vector_double& x) const {
  const std::array<double, 5> p = full(x);
  return Gains::uniform(scenario_->dof(), p[0], p[1], p[2], p[3], p[4]);
}

void check_candidate(const pagmo::vector_double& x, bool iopid, int dof) {
  static constexpr const char* kNames[3] = {"kp", "ki", "kd"};
  const std::size_t dimension = iopid ? 3 : 5;
  if (x.size() != dimension) {
    throw std::invalid_argument("expected " + std::to_string(dimension) + " values (" +
                                (iopid ? "kp, ki, kd" : "kp, ki, kd, lambda, mu") + "), got " +
                                std::to_string(x.size()));
  }
  for (std::size_t k = 0; k < 3; ++k) {
    if (x[k] < 0.0) {
      throw std::invalid_argument(std::string(kNames[k]) + ": must be >= 0, got " +
                                  json::shortest(x[k]));
    }
  }
  const double lambda = iopid ? 1.0 : x[3], mu = iopid ? 1.0 : x[4];
  validate(Gains::uniform(dof, x[0], x[1], x[2], lambda, mu), dof);
}

std::vector<double> torque_excess(const SimulationResult& result, const JointVector& limit,
                                  double row_period, int stride) {
  std::vector<double> excess(static_cast<std::size_t>(limit.size()), 0.0);
  const double control_period = row_period * stride;
  for (std::size_t k = 0; k < result.log.size(); k += static_cast<std::size_t>(stride)) {
    const LogRow& row = result.log[k];
    if (row.tau_commanded.size() != limit.size()) continue;
    for (Eigen::Index i = 0; i < limit.size(); ++i) {
      const double over = std::abs(row.tau_commanded[i]) - limit[i];
      if (over > 0.0 && std::isfinite(over)) {
        excess[static_cast<std::size_t>(i)] += control_period * over / limit[i];
      }
    }
  }
  return excess;
}

Evaluation TuningProblem::evaluate(const pagmo::vector_double& x, const OperatorBank* bank,
                                   SimulationResult* result) const {
  if (result == nullptr) return run_jobs({x}, /*scalar=*/true, *executor_).front();
  if (robust()) {
    throw std::invalid_argument(
        "TuningProblem::evaluate: a recorded simulation needs the nominal objective (the robust "
        "objective has " +
        std::to_string(variants()) + " plants)");
  }
  const Gains g = gains(x);
  SimulationOptions sim;
  std::shared_ptr<const OperatorBank> cached;
  if ((bank == nullptr || !bank->matches(g, scenario_->operators)) && cache_) {
    cached = cache_->get(g, scenario_->operators);
    bank = cached.get();
  }
  sim.operators = bank;
  // The excess integral is the simulator's exact metric (every control step); the log is
  // recorded because the caller asks for it.
  sim.record = true;
  sim.decimation = 1;
  const double cpu_start = thread_cpu_seconds();
  *result = simulate(*scenario_, g, sim);
  Evaluation e = evaluation_of(*result, *scenario_);
  e.cpu_seconds = thread_cpu_seconds() - cpu_start;
  return e;
}

std::vector<Evaluation> TuningProblem::evaluate_batch(
    const std::vector<pagmo::vector_double>& xs) const {
  return run_jobs(xs, /*scalar=*/false, *executor_);
}

std::vector<Evaluation> TuningProblem::evaluate_batch(const std::vector<pagmo::vector_double>& xs,
                                                      const Executor& executor) const {
  return run_jobs(xs, /*scalar=*/false, executor);
}

TuningProblem TuningProblem::fresh_copy() const {
  TuningProblem copy = *this;
  if (options_.bank_cache_size > 0)
    copy.cache_ = std::make_shared<BankCache>(options_.bank_cache_size);
  if (options_.evaluation_cache_size > 0) {
    copy.evaluations_ = std::make_shared<EvaluationCache>(options_.evaluation_cache_size);
  }
  return copy;
}

std::vector<Evaluation> TuningProblem::evaluate_batch(const std::vector<pagmo::vector_double>& xs,
                                                      std::span<const TuningProblem* const> owners,
                                                      const Executor& executor) const {
  if (owners.size() != xs.size()) {
    throw std::invalid_argument("TuningProblem::evaluate_batch: " + std::to_string(xs.size()) +
                                " candidates but " + std::to_string(owners.size()) + " owners");
  }
  for (const TuningProblem* owner : owners) {
    // A copy has the same scenario object, plants and options; only its cache may differ.
    const bool copy =
        owner != nullptr && owner->scenario_ == scenario_ && owner->plants_ == plants_ &&
        owner->options_.iopid == options_.iopid && owner->options_.penalty == options_.penalty &&
        owner->options_.penalty_weight == options_.penalty_weight &&
        owner->options_.death_cost == options_.death_cost &&
        owner->options_.batch_lanes == options_.batch_lanes &&
        owner->options_.lower == options_.lower && owner->options_.upper == options_.upper;
    if (!copy) {
      throw std::invalid_argument(
          "TuningProblem::evaluate_batch: an owner is not a copy of this problem");
    }
  }
  return run_jobs(xs, /*scalar=*/false, executor, owners);
}

std::size_t evaluation_job_width(int dof) {
  return kJobScalars + kJobJointVectors * static_cast<std::size_t>(std::max(dof, 0));
}

std::vector<Evaluation> TuningProblem::run_jobs(
    const std::vector<pagmo::vector_double>& xs, bool scalar, const Executor& executor,
    std::span<const TuningProblem* const> owners) const {
  const std::size_t n = xs.size();
  // Which candidates are simulated: the first occurrence of each gain set per cache that the
  // cache does not hold. The decision depends only on xs and the caches' contents, which every
  // process of an MPI run fills alike (the same calls in the same order), so all agree on the
  // jobs. Without an evaluation cache every candidate is simulated.
  constexpr std::size_t kAnswered = static_cast<std::size_t>(-1);
  std::vector<std::optional<Evaluation>> answers(n);
  std::vector<std::size_t> simulated_as(n, kAnswered);  // index into `todo`, or kAnswered
  std::vector<EvaluationCache::Key> keys(n);
  std::vector<pagmo::vector_double> todo;
  std::vector<const TuningProblem*> todo_owners;
  std::map<std::pair<const EvaluationCache*, EvaluationCache::Key>, std::size_t> first;
  for (std::size_t c = 0; c < n; ++c) {
    const TuningProblem* owner = owners.empty() ? this : owners[c];
    EvaluationCache* cache = owner != nullptr ? owner->evaluations_.get() : nullptr;
    if (cache != nullptr) {
      keys[c] = EvaluationCache::key_of(full(xs[c]));
      if ((answers[c] = cache->find(keys[c]))) {
        answers[c]->cpu_seconds = 0.0;
        cache->count_repeat();
        continue;
      }
      const auto [it, inserted] = first.emplace(std::make_pair(cache, keys[c]), todo.size());
      if (!inserted) {
        simulated_as[c] = it->second;
        cache->count_repeat();
        continue;
      }
    }
    simulated_as[c] = todo.size();
    todo.push_back(xs[c]);
    if (!owners.empty()) todo_owners.push_back(owners[c]);
  }
  std::vector<Evaluation> simulated;
  if (!todo.empty()) simulated = simulate_jobs(todo, scalar, executor, todo_owners);
  std::vector<Evaluation> evaluations;
  evaluations.reserve(n);
  std::vector<bool> stored(todo.size(), false);
  for (std::size_t c = 0; c < n; ++c) {
    if (answers[c]) {
      evaluations.push_back(std::move(*answers[c]));
      continue;
    }
    const std::size_t t = simulated_as[c];
    evaluations.push_back(simulated[t]);
    if (stored[t]) {  // a repeat within xs: simulated once, for its first occurrence
      evaluations.back().cpu_seconds = 0.0;
      continue;
    }
    stored[t] = true;
    const TuningProblem* owner = owners.empty() ? this : owners[c];
    if (owner != nullptr && owner->evaluations_) owner->evaluations_->insert(keys[c], simulated[t]);
  }
  return evaluations;
}

std::vector<Evaluation> TuningProblem::simulate_jobs(
    const std::vector<pagmo::vector_double>& xs, bool scalar, const Executor& executor,
    std::span<const TuningProblem* const> owners) const {
  const std::size_t n = xs.size(), nv = plants_.size();
  const int dof = scenario_->dof();
  const std::size_t width = evaluation_job_width(dof);
  std::vector<Gains> gains;
  gains.reserve(n);
  for (const pagmo::vector_double& x : xs) gains.push_back(this->gains(x));
  const int lanes = scalar ? 1 : options_.batch_lanes;
  const std::size_t per_chunk =
      scalar ? 1 : static_cast<std::size_t>(lanes == 0 ? default_batch_lanes() : lanes);
  // The candidates are cut into groups of `per_chunk` (the last one padded), and a chunk is one
  // group on one plant, one batched simulation (scalar: one job, so that a single candidate's
  // variants run in parallel): chunk k = group · variants + variant, job j = k · per_chunk +
  // lane. So a robust batch has groups × variants chunks to spread over threads and ranks, not
  // only the groups, and group-major order gives every rank's block of chunks the same mix of
  // plants (a variant with a mismatch runs the slower templated dynamics) (docs/scaling.md).
  // The boundaries depend on n, the variants and the batch width only, never on the executor's
  // threads or ranks; the padding slots are not simulated.
  const std::size_t groups = (n + per_chunk - 1) / per_chunk;
  auto job_of = [&](std::size_t candidate, std::size_t variant) {
    return ((candidate / per_chunk) * nv + variant) * per_chunk + candidate % per_chunk;
  };
  const std::vector<double> out = executor.run(
      groups * nv * per_chunk, width, per_chunk,
      [&](std::size_t begin, std::size_t end, double* rows) {
        const std::size_t k = begin / per_chunk;
        const std::size_t group = k / nv, v = k % nv;
        std::vector<std::size_t> candidates;
        for (std::size_t j = begin; j < end; ++j) {
          const std::size_t c = group * per_chunk + (j - begin);
          if (c < n) candidates.push_back(c);
        }
        if (candidates.empty()) return;
        const double cpu_start = thread_cpu_seconds();
        std::vector<Gains> g;
        std::vector<std::shared_ptr<const OperatorBank>> cached;
        std::vector<const OperatorBank*> banks;
        for (std::size_t c : candidates) {
          g.push_back(gains[c]);
          const std::shared_ptr<BankCache>& cache = owners.empty() ? cache_ : owners[c]->cache_;
          cached.push_back(cache ? cache->get(g.back(), scenario_->operators) : nullptr);
          banks.push_back(cached.back().get());
        }
        BatchOptions options;
        options.lanes = lanes;
        options.operators = banks;
        options.decimation = 1;
        const Scenario& plant = *plants_[v];
        const std::vector<SimulationResult> results = simulate_batch(plant, g, options);
        // The batch's CPU time, shared equally by its candidates (its lanes).
        const double cpu_each =
            (thread_cpu_seconds() - cpu_start) / static_cast<double>(candidates.size());
        for (std::size_t i = 0; i < candidates.size(); ++i) {
          Evaluation e = evaluation_of(results[i], plant);
          e.cpu_seconds = cpu_each;
          pack(e, dof, rows + (job_of(candidates[i], v) - begin) * width);
        }
      });
  std::vector<Evaluation> evaluations;
  evaluations.reserve(n);
  std::vector<double> rows(nv * width);
  for (std::size_t c = 0; c < n; ++c) {
    for (std::size_t v = 0; v < nv; ++v) {
      const double* row = out.data() + job_of(c, v) * width;
      std::copy(row, row + width, rows.begin() + static_cast<std::ptrdiff_t>(v * width));
    }
    evaluations.push_back(combine(rows.data()));
  }
  return evaluations;
}

Evaluation TuningProblem::combine(const double* rows) const {
  const int dof = scenario_->dof();
  const std::size_t width = evaluation_job_width(dof);
  if (!robust()) return unpack(rows, dof);
  Evaluation e;
  std::vector<double> costs;
  std::size_t costliest = 0;
  for (std::size_t v = 0; v < plants_.size(); ++v) {
    e.variants.push_back(unpack(rows + v * width, dof));
    const Evaluation& ev = e.variants.back();
    costs.push_back(ev.cost);
    if (ev.cost > e.variants[costliest].cost) costliest = v;
    e.itae += ev.itae;
    e.penalty += ev.penalty;
    e.excess += ev.excess;
    e.diverged = e.diverged || ev.diverged;
    e.cpu_seconds += ev.cpu_seconds;
  }
  const double count = static_cast<double>(plants_.size());
  e.itae /= count;
  e.penalty /= count;
  e.excess /= count;
  e.metrics = e.variants[costliest].metrics;
  e.cost = robust_aggregate(scenario_->robust.aggregate, scenario_->robust.alpha, costs);
  return e;
}

Evaluation TuningProblem::evaluation_of(const SimulationResult& r, const Scenario& plant) const {
  Evaluation e;
  e.metrics = r.metrics;
  e.itae = r.metrics.itae;
  e.diverged = r.metrics.diverged;
  e.excess = r.metrics.torque_excess.sum();
  double saturated = 0.0;
  for (Eigen::Index i = 0; i < r.metrics.saturated_time.size(); ++i) {
    saturated += r.metrics.saturated_time[i];
  }
  switch (options_.penalty) {
    case Penalty::kExcess:
      e.penalty = options_.penalty_weight * e.excess;
      break;
    case Penalty::kSaturatedTime:
      e.penalty = options_.penalty_weight * saturated;
      break;
    case Penalty::kDeath:
      e.penalty = saturated > 0.0 ? options_.death_cost : 0.0;
      break;
    case Penalty::kNone:
      e.penalty = 0.0;
      break;
  }
  e.cost = e.diverged ? r.metrics.cost : e.itae + e.penalty;
  if (!std::isfinite(e.cost)) e.cost = 2.0 * plant.divergence.penalty;
  return e;
}

pagmo::vector_double TuningProblem::fitness(const pagmo::vector_double& x) const {
  return {evaluate(x).cost};
}

}  // namespace fopid::tuner
