// A simulation scenario: robot model, reference, gains, operators, disturbances, noise, step
// sizes, mismatch — everything a run needs, as a plain value of the core (no file I/O here).
// The application layer fills it from YAML (fopid/scenario_yaml.hpp, keys in
// scenarios/README.md); a C++ caller may also fill it directly and check it with validate().
//
// What it is for
//   `Scenario` is an immutable value once built: models loaded, the reference built, every
//   number validated. simulate() (simulator.hpp) only reads it, so one Scenario serves many
//   concurrent runs.
//
// Usage
//   fopid::Scenario sc;  sc.model = sc.plant = fopid::make_templated_dynamics(chain);
//   sc.reference = ...;  sc.gains = fopid::Gains::uniform(sc.dof(), 50, 10, 20, 0.5, 0.9);
//   ... (the vectors sized to sc.dof())
//   fopid::validate(sc);                       // throws ScenarioError naming the field
//   const fopid::SimulationResult r = fopid::simulate(sc, sc.gains);
//
// Errors: ScenarioError is the project's input error for scenarios; the YAML loader's messages
// read "file:line:column: key: reason".
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fopid/controller.hpp"
#include "fopid/disturbance.hpp"
#include "fopid/dynamics.hpp"
#include "fopid/trajectory.hpp"

namespace fopid {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FrictionOptions {
  bool plant = true;             // the plant has the model's friction F(q̇)
  bool compensate = true;        // the controller's N̂ includes F̂ (same smoothing)
  double velocity_scale = 1e-2;  // rad/s; sign(q̇) ≈ tanh(q̇ / scale), keeps RK4 accurate
};

struct DivergenceOptions {
  double error_bound = 10.0;  // rad; |e_i| beyond it stops the run
  double penalty = 1e6;       // cost of a diverged run (× (2 − t_stop / horizon))
};

// tuning.bounds: the search box of `fopid tune` for (kp, ki, kd, λ, μ), each optional (the
// tuner's default where absent). Read by the YAML loader, used by the tuner only.
struct TuningBounds {
  static constexpr std::array<std::string_view, 5> kNames = {"kp", "ki", "kd", "lambda", "mu"};
  std::array<std::optional<std::pair<double, double>>, 5> range{};  // [lo, hi] by kNames order
};

// Why [lo, hi] is not a usable search range for the gain `name` (one of TuningBounds::kNames),
// or "" if it is: both finite, lo < hi, inside the operators' ranges (kp, ki, kd >= 0;
// λ in (0, 1]; μ in (0, 2)). Shared by the scenario reader and `fopid tune --bounds`.
inline std::string tuning_bound_violation(std::string_view name, double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return "bounds must be finite";
  if (!(lo < hi)) return "lower bound must be < upper bound";
  if (name == "lambda") {
    if (!(lo > 0.0) || hi > 1.0) return "must lie in (0, 1] (the fractional integral's orders)";
  } else if (name == "mu") {
    if (!(lo > 0.0) || !(hi < 2.0))
      return "must lie in (0, 2) (the fractional derivative's orders)";
  } else if (lo < 0.0) {
    return "must be >= 0";
  }
  return "";
}

// ---- Robust objective (scenario key `robust`, docs/tuner.md "Robust objective") ----
//
// The tuner simulates every candidate on each plant variant (the controller keeps the nominal
// model) and minimises an aggregate of the per-variant costs J_1 .. J_N:
//   mean   (1/N) Σ_v J_v;
//   worst  max_v J_v;
//   cvar   the mean of the worst (1 − α) share: with J_(1) >= J_(2) >= ... sorted and
//          m = (1 − α) N, CVaR_α = (Σ_{k <= ⌊m⌋} J_(k) + (m − ⌊m⌋) J_(⌊m⌋+1)) / m, and
//          CVaR_α = J_(1) (the worst) when m < 1. So m = N gives the mean (α → 0), m an integer
//          the mean of the m costliest variants, and a fraction of the next one in between
//          (the discrete Rockafellar–Uryasev CVaR).

enum class RobustAggregate { kMean, kWorst, kCvar };

// "mean", "worst", "cvar".
std::string to_string(RobustAggregate aggregate);
// The aggregate of that name; nullopt otherwise.
std::optional<RobustAggregate> parse_robust_aggregate(std::string_view name);

// The aggregate above of `costs` (not empty; alpha in (0, 1) for kCvar, ignored otherwise).
// Throws std::invalid_argument for an empty list or such an alpha.
double robust_aggregate(RobustAggregate aggregate, double alpha, std::span<const double> costs);

// One plant of a robust objective: its mismatch from the nominal chain and the plant built
// from it once, when the scenario is read (the nominal `model` itself when mismatch.any() is
// false).
struct PlantVariant {
  std::string name;
  PlantMismatch mismatch;
  DynamicsPtr plant;
};

// robust.samples: `count` variants drawn from `seed`, each key uniform on its [lo, hi]
// (draw_plant_samples). An absent range leaves that part of the plant nominal.
inline constexpr int kMaxRobustSamples = 4096;  // count <= this (the variants multiply J's cost)
struct RobustSamples {
  int count = 0;
  std::uint64_t seed = 1;
  std::optional<std::pair<double, double>> payload_mass;                // kg
  std::optional<std::array<std::pair<double, double>, 3>> payload_com;  // m, tool frame
  std::optional<std::pair<double, double>> link_mass_scale;             // per body, independent
  std::optional<std::pair<double, double>> friction_scale;              // per joint, independent
};

// `samples.count` mismatches drawn reproducibly from `samples.seed` for a robot of `dof` joints:
// a 64-bit Mersenne Twister (std::mt19937_64, whose sequence the C++ standard fixes) seeded with
// the seed; every value is lo + u (hi − lo) with u = (next() >> 11) · 2⁻⁵³ in [0, 1), drawn in
// this order per sample: payload_mass, payload_com x, y, z, link_mass_scale body 1 .. dof,
// friction_scale joint 1 .. dof (absent keys draw nothing). The same seed gives the same
// samples on every platform.
std::vector<PlantMismatch> draw_plant_samples(const RobustSamples& samples, int dof);

struct RobustObjective {
  RobustAggregate aggregate = RobustAggregate::kMean;
  double alpha = 0.9;  // kCvar only: the tail is the worst (1 − alpha) share
  // The listed variants, then the drawn samples ("sample_1", ...), in that order.
  std::vector<PlantVariant> variants;
  std::optional<RobustSamples> samples;  // as given (the variants hold the drawn plants)

  bool enabled() const { return !variants.empty(); }
};

struct Scenario {
  std::string name;                  // file stem unless given
  std::filesystem::path source;      // the YAML file ("" if parsed from text)
  std::filesystem::path model_path;  // resolved URDF
  DynamicsPtr model;                 // the controller's (nominal) model
  DynamicsPtr plant;                 // the simulated robot (== model without mismatch)
  Reference reference;
  JointVector initial_offset;      // q(0) = q_d(0) + offset, rad
  JointVector initial_velocity;    // q̇(0), rad/s
  JointVector effort_limit;        // N·m, saturation of eq. (23) (model's or overridden)
  JointVector armature;            // kg·m², reflected rotor inertia added to the diagonal
                                   // of M in both plant and controller model (default 0)
  Gains gains;                     // default gains (Table 2 for the paper)
  OperatorOptions operators;       // method, definition, step, horizon, ε
  AntiWindup anti_windup;          // of the integral term; none (the paper) by default
  double horizon = 10.0;           // s, simulated time
  double control_period = 1e-3;    // s, controller rate and zero-order hold
  double integration_step = 1e-3;  // s, RK4 step; divides control_period
  FrictionOptions friction;
  std::vector<TorqueDisturbance> disturbances;
  std::vector<SensorNoise> noise;  // position noise and how each joint's velocity is measured
  std::uint64_t seed = 1;
  PlantMismatch mismatch;
  DivergenceOptions divergence;
  int output_decimation = 10;      // trajectory.csv keeps every n-th control sample
  std::vector<std::string> notes;  // remarks made while loading (e.g. model path chosen)
  TuningBounds tuning_bounds;      // tuning.bounds (the tuner's box; empty = its default)
  RobustObjective robust;          // robust (the tuner's objective); empty = the nominal plant

  int dof() const { return model ? model->dof() : 0; }
};

// Validation shared by the loader and simulate(): throws ScenarioError (without a position).
void validate(const Scenario& scenario);

}  // namespace fopid
