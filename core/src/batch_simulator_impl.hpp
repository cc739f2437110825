// The batched closed loop for one instruction set (included by batch_simulator_<arch>.cpp, each
// compiled for its set with -ffp-contract=off). W = xsimd::batch<double, Arch>::size candidates
// advance together; each lane performs the operations of simulate()'s loop (simulator.cpp) in
// the same order, so that its results are the scalar run's (docs/simulator.md, "Batched
// simulation"). Internal to the core.
#pragma once

#include "fopid/batch_dynamics.hpp"  // first: xsimd with this set's names

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "anti_windup_input.hpp"
#include "batch_lanes.hpp"
#include "fopid/batch_simulator.hpp"
#include "fopid/simulator.hpp"
#include "joint_sum.hpp"
#include "plant.hpp"
#include "step_formulas.hpp"

namespace fopid::detail {

template <class A>
constexpr SimdArch arch_of() {
  if constexpr (std::is_same_v<A, xsimd::avx512f>) {
    return SimdArch::kAvx512;
  } else if constexpr (std::is_same_v<A, xsimd::avx2>) {
    return SimdArch::kAvx2;
  } else {
    static_assert(std::is_same_v<A, xsimd::sse2>, "unsupported instruction set");
    return SimdArch::kSse2;
  }
}

template <class A>
struct DynamicsCall<xsimd::batch<double, A>> {
  using B = xsimd::batch<double, A>;
  static void mass_and_bias(const RobotDynamics& d, const LaneVector<B>& q, const LaneVector<B>& qd,
                            LaneMatrix<B>& M, LaneVector<B>& b) {
    d.mass_and_bias_batch(arch_of<A>(), reinterpret_cast<const double*>(q.data()),
                          reinterpret_cast<const double*>(qd.data()),
                          reinterpret_cast<double*>(M.data()), reinterpret_cast<double*>(b.data()));
  }
};

// One term's soe operators (I^λ or D^μ) of every joint and lane: SoeQuadratureBatch's
// recursion (one running sum per channel, modes in order) with per-lane coefficients; a lane
// whose kernel has fewer modes than the widest has zero modes appended (decay, B, D = 0), which
// leave its sums unchanged.
template <class B>
class SoeLanes {
 public:
  static constexpr std::size_t W = B::size;

  SoeLanes(const SoeQuadrature* const* lanes, int channels) : channels_(channels) {
    std::size_t modes = 0;
    for (std::size_t l = 0; l < W; ++l) {
      lane_modes_[l] = lanes[l]->modes();
      modes = std::max(modes, lane_modes_[l]);
    }
    modes_ = modes;
    decay_.assign(modes, B(0.0));
    now_.assign(modes, B(0.0));
    carry_.assign(modes, B(0.0));
    state_.assign(modes * static_cast<std::size_t>(channels), B(0.0));
    alignas(64) double c[3][W];
    std::vector<double> e(modes * W, 0.0), bn(modes * W, 0.0), d(modes * W, 0.0);
    for (std::size_t l = 0; l < W; ++l) {
      const SoeQuadrature::Coefficients k = lanes[l]->coefficients();
      c[0][l] = k.c_now;
      c[1][l] = k.c_prev;
      c[2][l] = k.sum_now;
      for (std::size_t m = 0; m < k.decay.size(); ++m) {
        e[m * W + l] = k.decay[m];
        bn[m * W + l] = k.now[m];
        d[m * W + l] = k.carry[m];
      }
    }
    c_now_ = B::load_aligned(c[0]);
    c_prev_ = B::load_aligned(c[1]);
    sum_now_ = B::load_aligned(c[2]);
    for (std::size_t m = 0; m < modes; ++m) {
      decay_[m] = B::load_unaligned(&e[m * W]);
      now_[m] = B::load_unaligned(&bn[m * W]);
      carry_[m] = B::load_unaligned(&d[m * W]);
    }
  }

  void step(const B* x, B* y) {
    const int n = channels_;
    B* z = state_.data();
    if (!started_) {  // V = 0 at t_0: Z = −B x_0
      started_ = true;
      for (int c = 0; c < n; ++c) {
        prev_[c] = x[c];
        y[c] = B(0.0);
      }
      for (std::size_t l = 0; l < modes_; ++l) {
        for (int c = 0; c < n; ++c) z[l * n + c] = -now_[l] * x[c];
      }
      return;
    }
    advance_dispatch(x, y, std::make_integer_sequence<int, kMaxDof>{});
  }

  // The state of every lane from its carry (compaction); a lane's appended zero modes start at
  // zero, where they stay.
  void load(const TermCarry* const* lanes, bool started) {
    const int n = channels_;
    alignas(64) double v[W];
    started_ = started;
    if (!started) return;  // no state yet
    for (int c = 0; c < n; ++c) {
      for (std::size_t l = 0; l < W; ++l) v[l] = lanes[l]->prev[c];
      prev_[c] = B::load_aligned(v);
    }
    for (std::size_t m = 0; m < modes_; ++m) {
      for (int c = 0; c < n; ++c) {
        const std::size_t at = m * static_cast<std::size_t>(n) + static_cast<std::size_t>(c);
        for (std::size_t l = 0; l < W; ++l) v[l] = m < lane_modes_[l] ? lanes[l]->z[at] : 0.0;
        state_[at] = B::load_aligned(v);
      }
    }
  }

  // Lane l's state into its carry (its own modes).
  void save(std::size_t l, TermCarry& to) const {
    if (!started_) return;  // no state yet
    const int n = channels_;
    alignas(64) double v[W];
    for (int c = 0; c < n; ++c) {
      prev_[c].store_aligned(v);
      to.prev[c] = v[l];
    }
    for (std::size_t at = 0; at < lane_modes_[l] * static_cast<std::size_t>(n); ++at) {
      state_[at].store_aligned(v);
      to.z[at] = v[l];
    }
  }

  bool started() const { return started_; }

 private:
  // One step after the first for C = channels_ channels. C is a compile-time constant so that
  // the running sums and the previous inputs stay in registers: with a run-time count they lived
  // on the stack, and every mode's sum went through a store and a reload (a latency chain per
  // mode). The operations and their order are those of SoeQuadratureBatch::step.
  template <int C>
  void advance(const B* x, B* y) {
    B sum[C], p[C];
    for (int c = 0; c < C; ++c) {
      sum[c] = B(0.0);
      p[c] = prev_[c];
    }
    B* z = state_.data();
    for (std::size_t l = 0; l < modes_; ++l, z += C) {
      const B el = decay_[l], dl = carry_[l];
      for (int c = 0; c < C; ++c) {
        sum[c] += z[c];
        z[c] = el * z[c] + dl * p[c];
      }
    }
    for (int c = 0; c < C; ++c) {
      y[c] = c_now_ * x[c] + c_prev_ * p[c] + (sum_now_ * p[c] + sum[c]);
      prev_[c] = x[c];
    }
  }

  template <int... C>
  void advance_dispatch(const B* x, B* y, std::integer_sequence<int, C...>) {
    ((channels_ == C + 1 ? advance<C + 1>(x, y) : void()), ...);
  }

  int channels_;
  std::size_t modes_ = 0;
  std::size_t lane_modes_[W];  // each lane's own kernel size
  B c_now_, c_prev_, sum_now_;
  std::vector<B> decay_, now_, carry_, state_;  // per mode; state Z[l][c]
  B prev_[kMaxDof];
  bool started_ = false;
};

// One term's IIR cascades (the Oustaloup methods) of every joint and lane: IirCascade::step's
// operations in its order, y = b0 v + b1 x1 + b2 x2 − a1 y1 − a2 y2 section after section, with
// per-lane coefficients. Every lane has the same sections (one method and band per scenario);
// the channels of a section run together, the sections of a channel one after the other.
template <class B>
class IirLanes {
 public:
  static constexpr std::size_t W = B::size;

  IirLanes(const IirCascade* const* lanes, int channels)
      : channels_(channels), sections_(lanes[0]->sections()) {
    alignas(64) double v[W];
    for (std::size_t l = 0; l < W; ++l) {
      if (lanes[l]->sections() != sections_) {
        throw std::logic_error("IirLanes: the lanes' cascades differ in their sections");
      }
      v[l] = lanes[l]->gain();
    }
    gain_ = B::load_aligned(v);
    coefficients_.resize(5 * sections_);
    for (std::size_t s = 0; s < sections_; ++s) {
      const auto gather = [&](double Biquad::*k) {
        for (std::size_t l = 0; l < W; ++l) v[l] = lanes[l]->section_coefficients()[s].*k;
        return B::load_aligned(v);
      };
      coefficients_[5 * s + 0] = gather(&Biquad::b0);
      coefficients_[5 * s + 1] = gather(&Biquad::b1);
      coefficients_[5 * s + 2] = gather(&Biquad::b2);
      coefficients_[5 * s + 3] = gather(&Biquad::a1);
      coefficients_[5 * s + 4] = gather(&Biquad::a2);
    }
    state_.assign(state_size(), B(0.0));
  }

  // Doubles of state per lane: [section][channel][x1, x2, y1, y2].
  std::size_t state_size() const {
    return kIirStatePerSection * sections_ * static_cast<std::size_t>(channels_);
  }

  void step(const B* x, B* y) { step_dispatch(x, y, std::make_integer_sequence<int, kMaxDof>{}); }

  void load(const TermCarry* const* lanes) {
    alignas(64) double v[W];
    for (std::size_t at = 0; at < state_.size(); ++at) {
      for (std::size_t l = 0; l < W; ++l) v[l] = lanes[l]->z[at];
      state_[at] = B::load_aligned(v);
    }
  }

  void save(std::size_t l, TermCarry& to) const {
    alignas(64) double v[W];
    for (std::size_t at = 0; at < state_.size(); ++at) {
      state_[at].store_aligned(v);
      to.z[at] = v[l];
    }
  }

 private:
  // One step for C = channels_ channels, C a compile-time constant so that the channels' values
  // between sections stay in registers (as SoeLanes::advance).
  template <int C>
  void step_channels(const B* x, B* y) {
    B v[C];
    for (int c = 0; c < C; ++c) v[c] = gain_ * x[c];
    B* st = state_.data();
    for (std::size_t s = 0; s < sections_; ++s) {
      const B* k = &coefficients_[5 * s];
      for (int c = 0; c < C; ++c, st += kIirStatePerSection) {
        const B out = k[0] * v[c] + k[1] * st[0] + k[2] * st[1] - k[3] * st[2] - k[4] * st[3];
        st[1] = st[0];
        st[0] = v[c];
        st[3] = st[2];
        st[2] = out;
        v[c] = out;
      }
    }
    for (int c = 0; c < C; ++c) y[c] = v[c] + B(0.0);  // + the (zero) Riemann–Liouville term
  }

  template <int... C>
  void step_dispatch(const B* x, B* y, std::integer_sequence<int, C...>) {
    ((channels_ == C + 1 ? step_channels<C + 1>(x, y) : void()), ...);
  }

  int channels_;
  std::size_t sections_;
  B gain_;
  std::vector<B> coefficients_;  // per section: b0, b1, b2, a1, a2
  std::vector<B> state_;
};

// One term (I^λ or D^μ) of every joint and lane in the form the group shares (LaneJob): the soe
// recursion or the IIR cascade above, or the integer PID's operators as FractionalOperator::step
// runs them on their core, TrapezoidIntegrator (y_0 = 0, y_n = y_{n-1} + (h/2)(x_{n-1} + x_n)),
// Identity and BackwardDifference (y_0 = 0, y_n = (x_n − x_{n-1})/h); step() then adds the
// (zero) Riemann–Liouville term, as here. `lanes[l]` is lane l's operator of the term (every
// joint's is the same).
template <class B>
class TermLanes {
 public:
  static constexpr std::size_t W = B::size;

  // step: the trapezoid's or the difference's h [s].
  TermLanes(TermForm form, const FractionalOperator* const* lanes, double step, int channels)
      : form_(form), channels_(channels), step_(step), half_step_(0.5 * step) {
    if (form_ == TermForm::kSoe) {
      const SoeQuadrature* soe[W];
      for (std::size_t l = 0; l < W; ++l) soe[l] = lanes[l]->bare_soe();
      soe_.emplace(soe, channels);
    } else if (form_ == TermForm::kIir) {
      const IirCascade* iir[W];
      for (std::size_t l = 0; l < W; ++l) iir[l] = lanes[l]->bare<IirCascade>();
      iir_.emplace(iir, channels);
    }
    for (int c = 0; c < channels; ++c) sum_[c] = prev_[c] = B(0.0);
  }

  void step(const B* x, B* y) {
    const int n = channels_;
    switch (form_) {
      case TermForm::kSoe:
        soe_->step(x, y);
        return;
      case TermForm::kIir:
        iir_->step(x, y);
        return;
      case TermForm::kTrapezoid:
        for (int c = 0; c < n; ++c) {
          sum_[c] = started_ ? sum_[c] + B(half_step_) * (prev_[c] + x[c]) : B(0.0);
          prev_[c] = x[c];
          y[c] = sum_[c] + B(0.0);
        }
        started_ = true;
        return;
      case TermForm::kIdentity:
        for (int c = 0; c < n; ++c) y[c] = x[c] + B(0.0);
        return;
      case TermForm::kDifference:
        for (int c = 0; c < n; ++c) {
          y[c] = (started_ ? (x[c] - prev_[c]) / B(step_) : B(0.0)) + B(0.0);
          prev_[c] = x[c];
        }
        started_ = true;
        return;
    }
  }

  // Every lane's state from its carry (compaction), `started` as the group's.
  void load(const TermCarry* const* lanes, bool started) {
    if (form_ == TermForm::kSoe) return soe_->load(lanes, started);
    if (form_ == TermForm::kIir) return iir_->load(lanes);  // no first-step case
    alignas(64) double v[W];
    started_ = started;
    for (int c = 0; c < channels_; ++c) {
      for (std::size_t l = 0; l < W; ++l) v[l] = lanes[l]->prev[c];
      prev_[c] = B::load_aligned(v);
      for (std::size_t l = 0; l < W; ++l) v[l] = lanes[l]->sum[c];
      sum_[c] = B::load_aligned(v);
    }
  }

  // Lane l's state into its carry.
  void save(std::size_t l, TermCarry& to) const {
    if (form_ == TermForm::kSoe) return soe_->save(l, to);
    if (form_ == TermForm::kIir) return iir_->save(l, to);
    alignas(64) double v[W];
    for (int c = 0; c < channels_; ++c) {
      prev_[c].store_aligned(v);
      to.prev[c] = v[l];
      sum_[c].store_aligned(v);
      to.sum[c] = v[l];
    }
  }

  bool started() const { return form_ == TermForm::kSoe ? soe_->started() : started_; }

 private:
  TermForm form_;
  int channels_;
  double step_;       // h [s]
  double half_step_;  // h/2 [s], computed as TrapezoidIntegrator does (0.5 * h)
  std::optional<SoeLanes<B>> soe_;
  std::optional<IirLanes<B>> iir_;
  B sum_[kMaxDof], prev_[kMaxDof];
  bool started_ = false;
};

// MetricsAccumulator (metrics.cpp) on lanes: the same operations in the same order (the sums
// over joints by joint_sum, as there). A lane that has ended is handed to LaneBook::finish
// first; what its accumulators do afterwards does not matter.
template <class B>
class SimdMetrics {
 public:
  static constexpr std::size_t W = B::size;

  SimdMetrics(const JointVector& band, const JointVector& limit, double h, int n) : n_(n), h_(h) {
    for (int i = 0; i < n; ++i) {
      band_[i] = band(i);
      limit_[i] = limit(i);
      max_abs_[i] = peak_c_[i] = peak_a_[i] = sat_[i] = excess_[i] = B(0.0);
      last_outside_[i] = B(-1.0);
      outside_now_[i] = B(0.0);
    }
  }

  void add_error(double t, const B* e) {
    B a[kMaxDof], q[kMaxDof];
    for (int i = 0; i < n_; ++i) {
      a[i] = xsimd::abs(e[i]);
      q[i] = e[i] * e[i];
    }
    const B abs_sum = joint_sum(a, n_), sq_sum = joint_sum(q, n_);
    if (have_previous_) {
      const double dt = t - previous_t_;
      iae_ += 0.5 * dt * (previous_abs_ + abs_sum);
      ise_ += 0.5 * dt * (previous_sq_ + sq_sum);
      itae_ += 0.5 * dt * (previous_t_ * previous_abs_ + t * abs_sum);
      itse_ += 0.5 * dt * (previous_t_ * previous_sq_ + t * sq_sum);
    }
    have_previous_ = true;
    previous_t_ = t;
    previous_abs_ = abs_sum;
    previous_sq_ = sq_sum;
    for (int i = 0; i < n_; ++i) {
      max_abs_[i] = xsimd::select(max_abs_[i] < a[i], a[i], max_abs_[i]);  // std::max
      const auto outside = a[i] > B(band_[i]);
      outside_now_[i] = xsimd::select(outside, B(1.0), B(0.0));
      last_outside_[i] = xsimd::select(outside, B(t), last_outside_[i]);
    }
  }

  void add_step(const B* tau_cmd, const B* tau, const B* qd) {
    for (int i = 0; i < n_; ++i) {
      const B c = xsimd::abs(tau_cmd[i]);
      const B a = xsimd::abs(tau[i]);
      peak_c_[i] = xsimd::select(peak_c_[i] < c, c, peak_c_[i]);
      peak_a_[i] = xsimd::select(peak_a_[i] < a, a, peak_a_[i]);
      const double l = limit_[i];
      if (l > 0.0) {
        const auto over_limit = c > B(l);
        sat_[i] = xsimd::select(over_limit, sat_[i] + h_, sat_[i]);
        const B over = (c - l) / l;
        excess_[i] =
            xsimd::select(over_limit & xsimd::isfinite(over), excess_[i] + h_ * over, excess_[i]);
      }
      energy_ += h_ * xsimd::abs(tau[i] * qd[i]);
    }
  }

  LaneMetrics lane(std::size_t l) const {
    LaneMetrics m{};
    m.itae = pick(itae_, l);
    m.iae = pick(iae_, l);
    m.ise = pick(ise_, l);
    m.itse = pick(itse_, l);
    m.energy = pick(energy_, l);
    for (int i = 0; i < n_; ++i) {
      m.max_abs_error[i] = pick(max_abs_[i], l);
      m.last_outside[i] = pick(last_outside_[i], l);
      m.outside_now[i] = pick(outside_now_[i], l);
      m.peak_commanded[i] = pick(peak_c_[i], l);
      m.peak_applied[i] = pick(peak_a_[i], l);
      m.saturated_time[i] = pick(sat_[i], l);
      m.torque_excess[i] = pick(excess_[i], l);
    }
    m.previous_abs = pick(previous_abs_, l);
    m.previous_sq = pick(previous_sq_, l);
    return m;
  }

  // Every lane's accumulators from its carry (compaction); `started`, `previous_t` as the
  // group's (have_previous, the previous sample's time).
  void load(const LaneMetrics* const* lanes, bool started, double previous_t) {
    alignas(64) double v[W];
    auto gather = [&](auto get) {
      for (std::size_t l = 0; l < W; ++l) v[l] = get(*lanes[l]);
      return B::load_aligned(v);
    };
    have_previous_ = started;
    previous_t_ = previous_t;
    itae_ = gather([](const LaneMetrics& m) { return m.itae; });
    iae_ = gather([](const LaneMetrics& m) { return m.iae; });
    ise_ = gather([](const LaneMetrics& m) { return m.ise; });
    itse_ = gather([](const LaneMetrics& m) { return m.itse; });
    energy_ = gather([](const LaneMetrics& m) { return m.energy; });
    previous_abs_ = gather([](const LaneMetrics& m) { return m.previous_abs; });
    previous_sq_ = gather([](const LaneMetrics& m) { return m.previous_sq; });
    for (int i = 0; i < n_; ++i) {
      max_abs_[i] = gather([i](const LaneMetrics& m) { return m.max_abs_error[i]; });
      last_outside_[i] = gather([i](const LaneMetrics& m) { return m.last_outside[i]; });
      outside_now_[i] = gather([i](const LaneMetrics& m) { return m.outside_now[i]; });
      peak_c_[i] = gather([i](const LaneMetrics& m) { return m.peak_commanded[i]; });
      peak_a_[i] = gather([i](const LaneMetrics& m) { return m.peak_applied[i]; });
      sat_[i] = gather([i](const LaneMetrics& m) { return m.saturated_time[i]; });
      excess_[i] = gather([i](const LaneMetrics& m) { return m.torque_excess[i]; });
    }
  }

  bool started() const { return have_previous_; }
  double previous_t() const { return previous_t_; }

 private:
  static double pick(const B& x, std::size_t l) {
    alignas(64) double v[W];
    x.store_aligned(v);
    return v[l];
  }
  int n_;
  double h_;
  double band_[kMaxDof], limit_[kMaxDof];
  B iae_ = B(0.0), ise_ = B(0.0), itae_ = B(0.0), itse_ = B(0.0), energy_ = B(0.0);
  B max_abs_[kMaxDof], last_outside_[kMaxDof], outside_now_[kMaxDof];
  B peak_c_[kMaxDof], peak_a_[kMaxDof], sat_[kMaxDof], excess_[kMaxDof];
  bool have_previous_ = false;
  double previous_t_ = 0.0;
  B previous_abs_ = B(0.0), previous_sq_ = B(0.0);
};

// The loop of simulate() (simulator.cpp, run<N>: N = 6 or 7, or Eigen::Dynamic for any other
// number of joints, as there) for W lanes (batch_lanes.hpp, LaneGroup):
// group.jobs[l] = (gains, bank) of lane l, all of them batch_supported, from step 0 or from
// where an earlier group of the same run stopped (group.at->resumed). Lane l's result goes to
// group.out[l]. When at most group.compact_at lanes still run, the loop stops at the top of a
// control step (before the step's work, after its divergence checks: the next loop redoes them
// on the running lanes and they pass again), hands each running lane's state over and returns
// true.
template <class A, int N>
bool run_batch(const Scenario& sc, const LaneGroup& group, const SimulationOptions& options) {
  using B = xsimd::batch<double, A>;
  constexpr std::size_t W = B::size;
  using Vec = LaneVector<B>;
  using Mat = LaneMatrix<B>;
  const int n = N == Eigen::Dynamic ? sc.dof() : N;
  const LaneJob* jobs = group.jobs;
  GroupCarry& at = *group.at;

  // Per-lane gains and operators.
  alignas(64) double tmp[W];
  auto gather = [&](auto get) {
    for (std::size_t l = 0; l < W; ++l) tmp[l] = get(l);
    return B::load_aligned(tmp);
  };
  Vec kp, ki, kd;
  for (int i = 0; i < n; ++i) {
    kp(i) = gather([&](std::size_t l) { return jobs[l].gains->kp(i); });
    ki(i) = gather([&](std::size_t l) { return jobs[l].gains->ki(i); });
    kd(i) = gather([&](std::size_t l) { return jobs[l].gains->kd(i); });
  }
  const FractionalOperator* integral_op[W];
  const FractionalOperator* derivative_op[W];
  for (std::size_t l = 0; l < W; ++l) {
    integral_op[l] = &jobs[l].bank->integrals().front();
    derivative_op[l] = &jobs[l].bank->derivatives().front();
  }
  TermLanes<B> integral(jobs[0].integral, integral_op, jobs[0].integral_step, n);
  TermLanes<B> derivative(jobs[0].derivative, derivative_op, jobs[0].derivative_step, n);
  const bool velocity_input = sc.operators.derivative_input == DerivativeInput::kVelocity;
  // Anti-windup (FopidLaw's): each lane's integrator input from the previous step's clamp, by
  // the registry's own function, lane by lane (a few calls per step beside the dynamics).
  const AntiWindupInput windup_input = anti_windup_input(sc.anti_windup.method);
  alignas(64) double ki_lane[kMaxDof][W] = {}, tracking_gain[kMaxDof][W] = {};
  alignas(64) double excess_torque[kMaxDof][W] = {}, excess_accel[kMaxDof][W] = {};
  if (windup_input != nullptr) {
    for (int i = 0; i < n; ++i) {
      for (std::size_t l = 0; l < W; ++l) {
        ki_lane[i][l] = jobs[l].gains->ki(i);
        tracking_gain[i][l] =
            anti_windup_tracking_gain(sc.anti_windup, ki_lane[i][l], jobs[l].gains->lambda(i));
      }
    }
  }

  NoiseGenerator& noise = *group.noise;
  // Differentiated velocity measurements (VelocitySensor::measure on lanes): per filter the
  // previous q_m and the filter's output of every lane.
  const VelocityFilters& velocity = *group.velocity;
  B velocity_previous[kMaxDof], velocity_state[kMaxDof];
  bool velocity_started = at.resumed && at.velocity_started;
  bool noisy[kMaxDof] = {};
  for (const SensorNoise& s : sc.noise) {
    for (int j : s.joints) noisy[j] = true;
  }
  Plant<N, B> plant(*sc.plant, sc.friction, sc.armature);
  const RobotDynamics& model = *sc.model;
  const bool shared_model = sc.plant.get() == sc.model.get();
  const double friction_scale = sc.friction.compensate ? sc.friction.velocity_scale : -1.0;

  const double h = sc.control_period;
  const long last_step = std::lround(sc.horizon / h);
  const int substeps = static_cast<int>(std::lround(h / sc.integration_step));
  const double dt = h / substeps;

  ReferenceSample ref;
  Vec q, qd, qm, qdm, e, e_dot, v, tau_cmd, tau, tau_total, qdd0, iv, dv, f, iw;
  Mat Mh;
  Vec bh;
  JointVector tau_d(n), nz(n);

  LaneBook book(sc, options, static_cast<int>(W), group.out);
  SimdMetrics<B> metrics(settling_band(sc.reference), sc.effort_limit, h, n);
  if (at.resumed) {
    const TermCarry* integral_carry[W];
    const TermCarry* derivative_carry[W];
    const LaneMetrics* metrics_carry[W];
    for (std::size_t l = 0; l < W; ++l) {
      integral_carry[l] = &group.carry[l]->integral;
      derivative_carry[l] = &group.carry[l]->derivative;
      metrics_carry[l] = &group.carry[l]->metrics;
    }
    for (int i = 0; i < n; ++i) {
      q(i) = gather([&](std::size_t l) { return group.carry[l]->q[i]; });
      qd(i) = gather([&](std::size_t l) { return group.carry[l]->qd[i]; });
      for (std::size_t l = 0; l < W; ++l) {
        excess_torque[i][l] = group.carry[l]->excess_torque[i];
        excess_accel[i][l] = group.carry[l]->excess_accel[i];
      }
    }
    for (int c = 0; c < velocity.count; ++c) {
      velocity_previous[c] =
          gather([&](std::size_t l) { return group.carry[l]->velocity_previous[c]; });
      velocity_state[c] = gather([&](std::size_t l) { return group.carry[l]->velocity_state[c]; });
    }
    integral.load(integral_carry, at.integral_started);
    derivative.load(derivative_carry, at.derivative_started);
    metrics.load(metrics_carry, at.metrics_started, at.metrics_previous_t);
  } else {
    sc.reference.evaluate(0.0, ref);
    for (int i = 0; i < n; ++i) {
      q(i) = B(ref.position(i) + sc.initial_offset(i));
      qd(i) = B(sc.initial_velocity(i));
    }
  }
  // Hands the running lanes over at the top of step k (compaction).
  auto stop_to_compact = [&](long k) {
    at.resumed = true;
    at.k = k;
    at.integral_started = integral.started();
    at.derivative_started = derivative.started();
    at.metrics_started = metrics.started();
    at.metrics_previous_t = metrics.previous_t();
    at.velocity_started = velocity_started;
    alignas(64) double x[kMaxDof][W], xd[kMaxDof][W], vp[kMaxDof][W], vs[kMaxDof][W];
    for (int i = 0; i < n; ++i) {
      q(i).store_aligned(x[i]);
      qd(i).store_aligned(xd[i]);
    }
    for (int c = 0; c < velocity.count; ++c) {
      velocity_previous[c].store_aligned(vp[c]);
      velocity_state[c].store_aligned(vs[c]);
    }
    for (std::size_t l = 0; l < W; ++l) {
      if (group.out[l] == nullptr) continue;  // padding: its carry is a running lane's
      LaneCarry& c = *group.carry[l];
      c.running = !book.done(static_cast<int>(l));
      if (!c.running) continue;
      for (int i = 0; i < n; ++i) {
        c.q[i] = x[i][l];
        c.qd[i] = xd[i][l];
        c.excess_torque[i] = excess_torque[i][l];
        c.excess_accel[i] = excess_accel[i][l];
      }
      for (int f = 0; f < velocity.count; ++f) {
        c.velocity_previous[f] = vp[f][l];
        c.velocity_state[f] = vs[f][l];
      }
      integral.save(l, c.integral);
      derivative.save(l, c.derivative);
      c.metrics = metrics.lane(l);
    }
  };

  alignas(64) double sq[kMaxDof][W], sqd[kMaxDof][W], se[kMaxDof][W], sc_[kMaxDof][W],
      st[kMaxDof][W], sqm[kMaxDof][W], sqdm[kMaxDof][W];
  auto store = [&](const Vec& x, double(*dst)[W]) {
    for (int i = 0; i < n; ++i) x(i).store_aligned(dst[i]);
  };
  // Ends the lanes of `mask` not ended yet (their accumulators as they are now).
  auto finish = [&](const LaneMask<B>& mask, double t, const char* reason) {
    if (!xsimd::any(mask)) return;
    xsimd::select(mask, B(1.0), B(0.0)).store_aligned(tmp);
    for (std::size_t l = 0; l < W; ++l) {
      if (tmp[l] != 0.0 && !book.done(static_cast<int>(l))) {
        book.finish(static_cast<int>(l), t, reason, metrics.lane(l));
      }
    }
  };

  long k = at.resumed ? at.k : 0;
  for (;; ++k) {
    const double t = static_cast<double>(k) * h;
    sc.reference.evaluate(t, ref);
    LaneMask<B> not_finite(false), too_far(false);
    for (int i = 0; i < n; ++i) {
      e(i) = ref.position(i) - q(i);
      not_finite = not_finite | !xsimd::isfinite(q(i)) | !xsimd::isfinite(qd(i));
    }
    for (int i = 0; i < n; ++i)
      too_far = too_far | (xsimd::abs(e(i)) > B(sc.divergence.error_bound));
    finish(not_finite, t, "state not finite");
    finish(too_far, t, "|e| above the divergence bound");
    if (book.active() == 0) break;
    if (book.active() <= group.compact_at) {
      stop_to_compact(k);
      return true;
    }
    metrics.add_error(t, e.data());
    if (options.record) {
      store(q, sq);
      store(qd, sqd);
      store(e, se);
    }

    // Controller (eq. (11), FopidLaw::step; eq. (12), computed_torque) on the measurement.
    nz.setZero();
    noise.add(k, nz);
    for (int i = 0; i < n; ++i) qm(i) = noisy[i] ? q(i) + nz(i) : q(i);
    // q̇_m: q̇, or on the differentiated joints y_k = y_{k−1} + α (Δq_m / h − y_{k−1}), y_0 = q̇(0).
    for (int i = 0; i < n; ++i) qdm(i) = qd(i);
    for (int c = 0; c < velocity.count; ++c) {
      const int j = velocity.joint[c];
      velocity_state[c] = velocity_started
                              ? filtered_velocity(velocity_state[c], qm(j), velocity_previous[c],
                                                  velocity.alpha[c], velocity.h)
                              : qd(j);
      velocity_previous[c] = qm(j);
      qdm(j) = velocity_state[c];
    }
    velocity_started = true;
    for (int i = 0; i < n; ++i) {
      e(i) = ref.position(i) - qm(i);
      e_dot(i) = ref.velocity(i) - qdm(i);
    }
    const B* integral_input = e.data();  // I^λ e, or I^λ x with anti-windup
    if (windup_input != nullptr) {
      alignas(64) double ev[W], xv[W];
      for (int i = 0; i < n; ++i) {
        e(i).store_aligned(ev);
        for (std::size_t l = 0; l < W; ++l) {
          xv[l] = windup_input(ev[l], ki_lane[i][l], excess_torque[i][l], excess_accel[i][l],
                               tracking_gain[i][l]);
        }
        iw(i) = B::load_aligned(xv);
      }
      integral_input = iw.data();
    }
    integral.step(integral_input, iv.data());
    derivative.step(velocity_input ? e_dot.data() : e.data(), dv.data());
    for (int i = 0; i < n; ++i) {
      v(i) = ref.acceleration(i) + kp(i) * e(i) + ki(i) * iv(i) + kd(i) * dv(i);
    }
    DynamicsCall<B>::mass_and_bias(model, qm, qdm, Mh, bh);
    for (int i = 0; i < n; ++i) Mh.m[i + i * n] += sc.armature(i);
    for (int i = 0; i < n; ++i) {  // as detail::multiply_add: Σ_k in order, then + b
      B s = Mh.m[i] * v(0);
      for (int c = 1; c < n; ++c) s = Mh.m[i + c * n] * v(c) + s;
      tau_cmd(i) = s + bh(i);
    }
    if (friction_scale >= 0.0) {
      friction_lanes<B>(model, qdm, n, friction_scale, f);
      for (int i = 0; i < n; ++i) tau_cmd(i) += f(i);
    }
    for (int i = 0; i < n; ++i) {  // saturate(): NaN → 0, clamp to ±limit
      const B c = xsimd::select(xsimd::isnan(tau_cmd(i)), B(0.0), tau_cmd(i));
      const double lim = sc.effort_limit(i);
      tau(i) = (lim > 0.0 && std::isfinite(lim))
                   ? xsimd::select(c < B(-lim), B(-lim), xsimd::select(B(lim) < c, B(lim), c))
                   : c;
    }
    // Anti-windup: this step's clamp, for the next step's integrator input
    // (FopidLaw::saturation_feedback: Δv_i = −(τ_cmd,i − τ_i) / M̂_ii, both 0 if not finite).
    if (windup_input != nullptr) {
      for (int i = 0; i < n; ++i) {
        B torque, accel;
        clamp_feedback(tau_cmd(i), tau(i), Mh.m[i + i * n], torque, accel);
        torque.store_aligned(excess_torque[i]);
        accel.store_aligned(excess_accel[i]);
      }
    }
    disturbance_torque(sc.disturbances, k, h, tau_d);

    if (options.record) {
      // e: the true error, as simulate() logs it (se holds it from the check above).
      store(tau_cmd, sc_);
      store(tau, st);
      store(qm, sqm);
      store(qdm, sqdm);
      book.log(k, t, &sq[0][0], &sqd[0][0], ref.position.data(), &se[0][0], &sc_[0][0], &st[0][0],
               &sqm[0][0], &sqdm[0][0]);
    }
    if (k == last_step) {
      finish(LaneMask<B>(true), t, nullptr);
      break;
    }
    metrics.add_step(tau_cmd.data(), tau.data(), qd.data());
    LaneMask<B> cmd_not_finite(false);
    for (int i = 0; i < n; ++i) cmd_not_finite = cmd_not_finite | !xsimd::isfinite(tau_cmd(i));
    finish(cmd_not_finite, t, "commanded torque not finite");
    if (book.active() == 0) break;

    // Plant (eq. (1)), zero-order hold on τ + τ_d.
    for (int i = 0; i < n; ++i) tau_total(i) = tau(i) + tau_d(i);
    bool reuse = shared_model;  // M̂, b̂ are the plant's at the true state (all lanes)
    for (int i = 0; i < n && reuse; ++i)
      reuse = xsimd::all(qm(i) == q(i)) && xsimd::all(qdm(i) == qd(i));
    LaneMask<B> failed(false);
    for (int s = 0; s < substeps; ++s) {
      const Vec* first = nullptr;
      if (reuse && s == 0) {
        failed = failed | plant.acceleration_from(Mh, bh, qd, tau_total, qdd0);
        first = &qdd0;
      }
      failed = failed | plant.rk4(q, qd, tau_total, dt, first);
    }
    book.plant_done(k);
    finish(failed, t + h, "plant mass matrix not positive definite");
  }
  at.k = k;
  return false;
}

}  // namespace fopid::detail

namespace fopid::detail {

// The loop for one instruction set: unrolled for 6 joints (industrial arms, the study's) and 7
// (most collaborative arms), sized at run time otherwise.
template <class A>
bool run_batch(const Scenario& sc, const LaneGroup& group, const SimulationOptions& options) {
  if (sc.dof() == 6) return run_batch<A, 6>(sc, group, options);
  if (sc.dof() == 7) return run_batch<A, 7>(sc, group, options);
  return run_batch<A, Eigen::Dynamic>(sc, group, options);
}

}  // namespace fopid::detail
