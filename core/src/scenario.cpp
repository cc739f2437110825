// Validation of a scenario value, shared by the YAML loader and simulate(); the robust
// objective's aggregates and samples.
#include "fopid/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

namespace fopid {

namespace {

constexpr std::pair<RobustAggregate, std::string_view> kAggregateNames[] = {
    {RobustAggregate::kMean, "mean"},
    {RobustAggregate::kWorst, "worst"},
    {RobustAggregate::kCvar, "cvar"}};

}  // namespace

std::string to_string(RobustAggregate aggregate) {
  for (const auto& [a, name] : kAggregateNames) {
    if (a == aggregate) return std::string(name);
  }
  return "?";
}

std::optional<RobustAggregate> parse_robust_aggregate(std::string_view name) {
  for (const auto& [a, n] : kAggregateNames) {
    if (n == name) return a;
  }
  return std::nullopt;
}

double robust_aggregate(RobustAggregate aggregate, double alpha, std::span<const double> costs) {
  if (costs.empty()) throw std::invalid_argument("robust aggregate: no costs");
  const double n = static_cast<double>(costs.size());
  switch (aggregate) {
    case RobustAggregate::kMean: {
      double sum = 0.0;
      for (double c : costs) sum += c;
      return sum / n;
    }
    case RobustAggregate::kWorst:
      return *std::max_element(costs.begin(), costs.end());
    case RobustAggregate::kCvar: {
      if (!(alpha > 0.0 && alpha < 1.0)) {
        throw std::invalid_argument("robust aggregate: cvar needs alpha in (0, 1)");
      }
      std::vector<double> sorted(costs.begin(), costs.end());
      std::sort(sorted.begin(), sorted.end(), std::greater<>());
      const double m = (1.0 - alpha) * n;  // the tail's size in variants, in (0, n)
      if (m < 1.0) return sorted.front();
      const std::size_t whole = static_cast<std::size_t>(std::floor(m));
      double sum = 0.0;
      for (std::size_t k = 0; k < whole; ++k) sum += sorted[k];
      const double fraction = m - static_cast<double>(whole);
      if (fraction > 0.0 && whole < sorted.size()) sum += fraction * sorted[whole];
      return sum / m;
    }
  }
  throw std::invalid_argument("robust aggregate: invalid enumerator");
}

std::vector<PlantMismatch> draw_plant_samples(const RobustSamples& samples, int dof) {
  if (samples.count < 0 || samples.count > kMaxRobustSamples) {
    throw std::invalid_argument("robust.samples.count must lie in 1.." +
                                std::to_string(kMaxRobustSamples));
  }
  std::mt19937_64 engine(samples.seed);
  // u in [0, 1) from the top 53 bits: defined by the engine alone (std::uniform_real_distribution
  // is not the same on every standard library).
  const auto draw = [&](const std::pair<double, double>& range) {
    const double u = static_cast<double>(engine() >> 11) * 0x1.0p-53;
    return range.first + u * (range.second - range.first);
  };
  std::vector<PlantMismatch> out;
  out.reserve(static_cast<std::size_t>(samples.count));
  for (int s = 0; s < samples.count; ++s) {
    PlantMismatch m;
    if (samples.payload_mass) m.payload_mass = draw(*samples.payload_mass);
    if (samples.payload_com) {
      for (int k = 0; k < 3; ++k) m.payload_com(k) = draw((*samples.payload_com)[k]);
    }
    if (samples.link_mass_scale) {
      for (int i = 0; i < dof; ++i) m.link_mass_scale.push_back(draw(*samples.link_mass_scale));
    }
    if (samples.friction_scale) {
      for (int i = 0; i < dof; ++i) m.friction_scale.push_back(draw(*samples.friction_scale));
    }
    out.push_back(std::move(m));
  }
  return out;
}

void validate(const Scenario& sc) {
  const std::string name = sc.name.empty() ? "scenario" : sc.name;
  const auto fail = [&](const std::string& m) { throw ScenarioError(name + ": " + m); };
  if (!sc.model) fail("model: none given");
  if (!sc.plant) fail("plant: none given");
  const int n = sc.dof();
  if (sc.plant->dof() != n) {
    fail("plant: " + std::to_string(sc.plant->dof()) + " joints, the model has " +
         std::to_string(n));
  }
  if (sc.reference.dof() != n) {
    fail("trajectory: " + std::to_string(sc.reference.dof()) + " joints, the model has " +
         std::to_string(n));
  }
  if (!(sc.control_period > 0.0) || !(sc.integration_step > 0.0) || !(sc.horizon > 0.0) ||
      !std::isfinite(sc.control_period) || !std::isfinite(sc.integration_step) ||
      !std::isfinite(sc.horizon)) {
    fail("step sizes and horizon must be finite and > 0");
  }
  // The same conditions as check_step_sizes, for scenarios built in code: RK4 substeps must
  // tile the zero-order-hold interval, and the step count must fit the loop's counter.
  const double ratio = sc.control_period / sc.integration_step;
  if (sc.integration_step > sc.control_period * (1.0 + 1e-12) ||
      std::abs(ratio - std::round(ratio)) > 1e-9 * ratio) {
    fail("integration_step must divide control_period");
  }
  if (sc.horizon < sc.control_period || sc.horizon / sc.control_period > 1e8) {
    fail("horizon must be between one control period and 1e8 control steps");
  }
  if (sc.horizon / sc.integration_step > 1e8) {
    fail("integration_step: at most 1e8 RK4 steps over the horizon (horizon / integration_step)");
  }
  if (sc.operators.control_period != sc.control_period) {
    fail(
        "operator step differs from control_period (the fractional operators of eq. (11) "
        "would run at the wrong rate)");
  }
  if (sc.initial_offset.size() != n || sc.initial_velocity.size() != n || sc.armature.size() != n ||
      sc.effort_limit.size() != n) {
    fail("vector sizes differ from the model's dof");
  }
  if (!sc.initial_offset.allFinite()) fail("initial_offset is not finite");
  if (!sc.initial_velocity.allFinite()) fail("initial_velocity is not finite");
  if (!sc.armature.allFinite()) fail("armature is not finite");
  if (!(sc.effort_limit.array() > 0.0).all()) fail("limits.effort must be > 0");
  if ((sc.armature.array() < 0.0).any()) fail("armature must be >= 0");
  if (!(sc.divergence.error_bound > 0.0) || !std::isfinite(sc.divergence.penalty)) {
    fail("divergence bound and penalty must be > 0 and finite");
  }
  if (sc.output_decimation < 1) fail("output.decimation must be >= 1");
  if (const std::string why = anti_windup_violation(sc.anti_windup); !why.empty()) fail(why);
  if (const std::string why = velocity_measurement_violation(sc.noise, n, sc.control_period);
      !why.empty()) {
    fail(why);
  }
  for (const PlantVariant& v : sc.robust.variants) {
    if (!v.plant || v.plant->dof() != n)
      fail("robust variant '" + v.name + "': no plant of the model's size");
  }
  if (sc.robust.enabled() && sc.robust.aggregate == RobustAggregate::kCvar &&
      !(sc.robust.alpha > 0.0 && sc.robust.alpha < 1.0)) {
    fail("robust.alpha must lie in (0, 1) for cvar");
  }
}

}  // namespace fopid
