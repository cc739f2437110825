// See fopid/tuner/problem.hpp.
#include "fopid/tuner/problem.hpp"

#include "fopid/batch_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <mutex>
#include <stdexcept>

namespace fopid::tuner {

namespace {

// One table for both directions of the penalty names.
constexpr std::pair<Penalty, const char*> kPenaltyNames[] = {{Penalty::kExcess, "excess"},
                                                             {Penalty::kSaturatedTime, "time"},
                                                             {Penalty::kDeath, "death"},
                                                             {Penalty::kNone, "none"}};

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
  const Gains g = gains(x);
  SimulationOptions sim;
  std::shared_ptr<const OperatorBank> cached;
  if ((bank == nullptr || !bank->matches(g, scenario_->operators)) && cache_) {
    cached = cache_->get(g, scenario_->operators);
    bank = cached.get();
  }
  sim.operators = bank;
  // The excess integral is the simulator's exact metric (every control step), so the log is
  // recorded only when the caller asks for it.
  sim.record = result != nullptr;
  sim.decimation = 1;
  SimulationResult local;
  SimulationResult& r = result ? *result : local;
  r = simulate(*scenario_, g, sim);
  return evaluation_of(r);
}

std::vector<Evaluation> TuningProblem::evaluate_batch(
    const std::vector<pagmo::vector_double>& xs) const {
  std::vector<Gains> gains;
  std::vector<std::shared_ptr<const OperatorBank>> cached;
  std::vector<const OperatorBank*> banks;
  for (const pagmo::vector_double& x : xs) {
    gains.push_back(this->gains(x));
    cached.push_back(cache_ ? cache_->get(gains.back(), scenario_->operators) : nullptr);
    banks.push_back(cached.back().get());
  }
  BatchOptions options;
  options.lanes = options_.batch_lanes;
  options.operators = banks;
  options.decimation = 1;
  const std::vector<SimulationResult> results = simulate_batch(*scenario_, gains, options);
  std::vector<Evaluation> out;
  out.reserve(results.size());
  for (const SimulationResult& r : results) out.push_back(evaluation_of(r));
  return out;
}

Evaluation TuningProblem::evaluation_of(const SimulationResult& r) const {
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
  if (!std::isfinite(e.cost)) e.cost = 2.0 * scenario_->divergence.penalty;
  return e;
}

pagmo::vector_double TuningProblem::fitness(const pagmo::vector_double& x) const {
  return {evaluate(x).cost};
}

}  // namespace fopid::tuner
