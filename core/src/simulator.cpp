// The closed loop (see simulator.hpp for the step order).
#include "fopid/simulator.hpp"

#include "plant.hpp"

#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace fopid {

namespace {

using detail::Plant;
using detail::settling_band;

// The loop of simulate() for N joints (N = Eigen::Dynamic: any number).
template <int N>
SimulationResult run(const Scenario& sc, const Gains& gains, const SimulationOptions& options,
                     const OperatorBank& bank) {
  const int n = sc.dof();
  FopidLaw law(gains, bank, sc.anti_windup);
  NoiseGenerator noise(sc.noise, n, sc.control_period, sc.seed);
  VelocitySensor velocity_sensor(sc.noise, n, sc.control_period);
  const bool anti_windup = law.anti_windup_active();
  Plant<N> plant(*sc.plant, sc.friction, sc.armature);
  const bool shared_model = sc.plant.get() == sc.model.get();
  const double friction_scale = sc.friction.compensate ? sc.friction.velocity_scale : -1.0;

  const double h = sc.control_period;
  const long last_step = std::lround(sc.horizon / h);
  const int substeps = static_cast<int>(std::lround(h / sc.integration_step));
  const double dt = h / substeps;
  const int decimation = options.decimation > 0 ? options.decimation : sc.output_decimation;

  ReferenceSample ref;
  sc.reference.evaluate(0.0, ref);
  JointVector q = ref.position + sc.initial_offset;
  JointVector qd = sc.initial_velocity;
  JointVector e, qm, qdm, v, tau_cmd, tau, tau_d(n), tau_total, qdd0;
  ModelTerms model_terms;  // M̂ (armature included), b̂ at the measurement

  MetricsAccumulator metrics(settling_band(sc.reference), sc.effort_limit, h);
  SimulationResult result;
  bool diverged = false;
  std::string reason;
  double t = 0.0;
  for (long k = 0;; ++k) {
    t = static_cast<double>(k) * h;
    sc.reference.evaluate(t, ref);
    e = ref.position - q;
    if (!q.allFinite() || !qd.allFinite()) {
      diverged = true;
      reason = "state not finite";
    } else if (e.cwiseAbs().maxCoeff() > sc.divergence.error_bound) {
      diverged = true;
      reason = "|e| above the divergence bound";
    }
    if (diverged) break;
    metrics.add_error(t, e);

    // Controller (eq. (12)) on the measurement: q_m with noise; q̇_m = q̇ (clean) or the
    // filtered difference of q_m (differentiated joints).
    qm = q;
    noise.add(k, qm);
    const JointVector* qd_measured = &qd;
    if (velocity_sensor.active()) {
      velocity_sensor.measure(qm, qd, qdm);
      qd_measured = &qdm;
    }
    law.step(ref, qm, *qd_measured, v);
    computed_torque<N>(*sc.model, sc.armature, qm, *qd_measured, v, friction_scale, model_terms,
                       tau_cmd);
    saturate(tau_cmd, sc.effort_limit, tau);
    // Anti-windup: this step's clamp shapes the integrator's input of the next (one-step delay).
    if (anti_windup) law.saturation_feedback(tau_cmd, tau, model_terms.mass);
    disturbance_torque(sc.disturbances, k, h, tau_d);

    if (options.record && k % decimation == 0) {
      result.log.push_back({t, q, qd, ref.position, e, tau_cmd, tau, qm, *qd_measured});
    }
    if (k == last_step) break;
    metrics.add_step(tau_cmd, tau, qd);
    if (!tau_cmd.allFinite()) {
      diverged = true;
      reason = "commanded torque not finite";
      break;
    }

    // Plant (eq. (1)), zero-order hold on τ + τ_d.
    tau_total = tau + tau_d;
    // M̂, b̂ are the plant's at the true state (b̂ = Ĉ(q_m, q̇_m) q̇_m + Ĝ needs q̇_m = q̇ too).
    const bool reuse = shared_model && qm == q && (qd_measured == &qd || qdm == qd);
    bool ok = true;
    for (int s = 0; s < substeps && ok; ++s) {
      const JointVector* first = nullptr;
      if (reuse && s == 0) {
        ok = !plant.acceleration_from(model_terms.mass, model_terms.bias, qd, tau_total, qdd0);
        first = &qdd0;
      }
      ok = ok && !plant.rk4(q, qd, tau_total, dt, first);
    }
    result.steps = k + 1;
    if (!ok) {
      diverged = true;
      reason = "plant mass matrix not positive definite";
      t += h;
      break;
    }
  }
  result.metrics = metrics.finish(t, sc.horizon, diverged, reason, sc.divergence.penalty);
  return result;
}

}  // namespace

SimulationResult simulate(const Scenario& sc, const Gains& gains,
                          const SimulationOptions& options) {
  // The boundary of the core: checked once per run (O(dof)), so the loop below trusts sizes,
  // finiteness and ranges. A bank that does not fit the gains is rebuilt here, and FopidLaw
  // refuses one that slipped through.
  validate(sc);
  validate(gains, sc.dof());
  if (options.decimation < 0) throw std::invalid_argument("decimation: must be >= 0");
  std::optional<OperatorBank> own_bank;
  const OperatorBank* bank = options.operators;
  if (bank == nullptr || !bank->matches(gains, sc.operators)) {
    own_bank.emplace(OperatorBank::build(gains, sc.operators));
    bank = &*own_bank;
  }
  // Compiled for 6 joints (industrial arms, the study's) and 7 (most collaborative arms):
  // fixed-size loops, the same operations as the run-time-sized one, about 7 % less CPU on a
  // 7-joint tuning (docs/simulator.md).
  if (sc.dof() == 6) return run<6>(sc, gains, options, *bank);
  if (sc.dof() == 7) return run<7>(sc, gains, options, *bank);
  return run<Eigen::Dynamic>(sc, gains, options, *bank);
}

FeasibilityReport check_feasibility(const Scenario& sc) {
  validate(sc);  // ScenarioError, as simulate(): a scenario built in code may be incomplete
  const int n = sc.dof();
  FeasibilityReport r;
  r.peak_torque.setZero(n);
  r.peak_time.setZero(n);
  r.limit = sc.effort_limit;
  const DynamicsInfo& info = sc.plant->info();
  JointVector tau, f;
  ReferenceSample ref;
  std::vector<bool> position_warned(n, false), velocity_warned(n, false);
  const long last_step = std::lround(sc.horizon / sc.control_period);
  for (long k = 0; k <= last_step; ++k) {
    const double t = static_cast<double>(k) * sc.control_period;
    sc.reference.evaluate(t, ref);
    sc.plant->inverse_dynamics(ref.position, ref.velocity, ref.acceleration, tau);
    tau += sc.armature.cwiseProduct(ref.acceleration);
    if (sc.friction.plant) {
      sc.plant->friction(ref.velocity, sc.friction.velocity_scale, f);
      tau += f;
    }
    for (int i = 0; i < n; ++i) {
      if (std::abs(tau(i)) > r.peak_torque(i)) {
        r.peak_torque(i) = std::abs(tau(i));
        r.peak_time(i) = t;
      }
      const double p = ref.position(i);
      if (!position_warned[i] && (p < info.position_lower(i) || p > info.position_upper(i))) {
        position_warned[i] = true;
        std::ostringstream s;
        s << "joint " << i + 1 << " (" << info.joint_names[i] << "): reference position " << p
          << " rad at t = " << t << " s is outside [" << info.position_lower(i) << ", "
          << info.position_upper(i) << "]";
        r.warnings.push_back(s.str());
      }
      const double vl = info.velocity_limit(i);
      if (!velocity_warned[i] && vl > 0.0 && std::abs(ref.velocity(i)) > vl) {
        velocity_warned[i] = true;
        std::ostringstream s;
        s << "joint " << i + 1 << " (" << info.joint_names[i] << "): reference velocity "
          << ref.velocity(i) << " rad/s at t = " << t << " s exceeds " << vl;
        r.warnings.push_back(s.str());
      }
    }
  }
  r.margin = r.limit - r.peak_torque;
  for (int i = 0; i < n; ++i) {
    if (r.limit(i) > 0.0 && std::isfinite(r.limit(i)) && r.margin(i) < 0.0) {
      r.feasible = false;
      std::ostringstream s;
      s << "joint " << i + 1 << " (" << info.joint_names[i] << ") needs " << r.peak_torque(i)
        << " N·m at t = " << r.peak_time(i) << " s, above its " << r.limit(i)
        << " N·m limit: the reference cannot be followed exactly under the torque limits";
      r.warnings.push_back(s.str());
    }
  }
  return r;
}

}  // namespace fopid
