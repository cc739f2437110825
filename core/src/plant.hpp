// The plant of eq. (1) (RK4 on (q, q̇), q̈ from an LDLᵀ solve) on a scalar type T: double for
// simulate() (simulator.cpp) and a SIMD batch of lanes for simulate_batch()
// (batch_simulator_impl.hpp), so that both loops run one implementation. Internal to the core.
//
// Every operation is written per element in one fixed order (no reassociation, no FMA: the
// batched translation units are compiled with -ffp-contract=off), so a lane of a batch gives
// bit for bit what the double instantiation gives for the same inputs, provided the dynamics
// do (docs/simulator.md, "Batched simulation").
#pragma once

#include <Eigen/Core>
#include <type_traits>

#include "fopid/dynamics.hpp"
#include "fopid/scenario.hpp"

namespace fopid::detail {

// Storage of one n-vector and one n×n matrix (column-major, leading dimension n) of T: the
// Eigen fixed-max-size types for double (the scalar loop's vectors), plain arrays otherwise.
template <class T>
struct LaneVector {
  T v[kMaxDof];
  T& operator()(Eigen::Index i) { return v[i]; }
  const T& operator()(Eigen::Index i) const { return v[i]; }
  T* data() { return v; }
  const T* data() const { return v; }
};
template <class T>
struct LaneMatrix {
  T m[kMaxDof * kMaxDof];
  T* data() { return m; }
  const T* data() const { return m; }
};
template <class T>
using PlantVector = std::conditional_t<std::is_same_v<T, double>, JointVector, LaneVector<T>>;
template <class T>
using PlantMatrix = std::conditional_t<std::is_same_v<T, double>, JointMatrix, LaneMatrix<T>>;

// Which lanes failed: bool for double, the batch's mask type otherwise.
template <class T>
using LaneMask = decltype(T() <= T());

// M (armature included) and b = C q̇ + G at (q, q̇) for every lane. The batched form is the
// dynamics' batch entry (RobotDynamics::mass_and_bias_batch) for the lanes' instruction set.
template <class T>
struct DynamicsCall;
template <>
struct DynamicsCall<double> {
  static void mass_and_bias(const RobotDynamics& d, const JointVector& q, const JointVector& qd,
                            JointMatrix& M, JointVector& b) {
    d.mass_and_bias(q, qd, M, b);
  }
};

// Solve M x = rhs for symmetric positive definite M (lower triangle read): M = L D Lᵀ with L
// unit lower triangular, written out and the reciprocals 1/D_j kept: one division per column
// and no square root. The simulator's RK4 stages are a serial chain (M → q̈ → the next stage's
// state → M), so the solve's latency, not its throughput, is what counts, and the square roots
// and divisions of L Lᵀ are the long links of that chain. N: the size at compile time (6,
// unrolled), or Eigen::Dynamic (the size given at construction, at most kMaxDof): the same
// operations in the same order either way, on double and on batches. False (for a batch: the
// lane's bit of the returned mask set) if M is not positive definite (a pivot D_j <= 0). A
// failed lane's x is garbage; the other lanes' are unaffected.
template <int N, class T = double>
class SpdSolver {
 public:
  explicit SpdSolver(int n) : n_(N == Eigen::Dynamic ? n : N) {}

  // Returns the lanes that failed (double: true = failed).
  LaneMask<T> solve(const PlantMatrix<T>& M, const PlantVector<T>& rhs, PlantVector<T>& x) {
    constexpr int C = N == Eigen::Dynamic ? kMaxDof : N;  // storage
    const int n = N == Eigen::Dynamic ? n_ : N;
    if constexpr (std::is_same_v<T, double>) x.resize(n);
    const T* a = M.data();  // compact column-major, leading dimension n
    T l[C][C];              // l[i][k] = L(i, k), k < i
    T ld[C][C];             // ld[i][k] = L(i, k) D_k
    T inv_d[C];             // 1 / D_j
    LaneMask<T> failed(false);
#pragma GCC unroll 6
    for (int j = 0; j < n; ++j) {
      T d = a[j + j * n];
#pragma GCC unroll 6
      for (int k = 0; k < j; ++k) d -= l[j][k] * ld[j][k];
      if constexpr (std::is_same_v<T, double>) {
        if (d <= 0.0) return true;
      } else {
        failed = failed | (d <= T(0.0));
      }
      inv_d[j] = 1.0 / d;
#pragma GCC unroll 6
      for (int i = j + 1; i < n; ++i) {
        T v = a[i + j * n];
#pragma GCC unroll 6
        for (int k = 0; k < j; ++k) v -= l[i][k] * ld[j][k];
        ld[i][j] = v;  // L(i, j) D_j
        l[i][j] = v * inv_d[j];
      }
    }
    T y[C];
#pragma GCC unroll 6
    for (int i = 0; i < n; ++i) {  // L y = rhs
      T v = rhs(i);
#pragma GCC unroll 6
      for (int k = 0; k < i; ++k) v -= l[i][k] * y[k];
      y[i] = v;
    }
#pragma GCC unroll 6
    for (int i = n - 1; i >= 0; --i) {  // D Lᵀ x = y
      T v = y[i] * inv_d[i];
#pragma GCC unroll 6
      for (int k = i + 1; k < n; ++k) v -= l[k][i] * x(k);
      x(i) = v;
    }
    return failed;
  }

 private:
  int n_;
};

// F(q̇) = damping q̇ + coulomb sign(q̇) (RobotDynamics::friction) for every lane: the batch
// runs each lane through std::tanh, so that its lanes equal the double path's bit for bit.
template <class T>
void friction_lanes(const RobotDynamics& d, const PlantVector<T>& qd, int n, double scale,
                    PlantVector<T>& f) {
  if constexpr (std::is_same_v<T, double>) {
    d.friction(qd, scale, f);
  } else {
    const DynamicsInfo& m = d.info();
    constexpr std::size_t W = T::size;
    alignas(64) double v[W], out[W];
    for (int i = 0; i < n; ++i) {
      qd(i).store_aligned(v);
      for (std::size_t l = 0; l < W; ++l) {
        const double sign =
            scale > 0.0 ? std::tanh(v[l] / scale) : (v[l] > 0.0 ? 1.0 : (v[l] < 0.0 ? -1.0 : 0.0));
        out[l] = m.damping(i) * v[l] + m.coulomb(i) * sign;
      }
      f(i) = T::load_aligned(out);
    }
  }
}

// The settling band of the metrics (metrics.hpp): max(2 % of the travel, 1e-3 rad) per joint.
inline JointVector settling_band(const Reference& reference) {
  return (0.02 * reference.travel().array()).max(1e-3).matrix();
}

// The plant of eq. (1) with RK4; state (q, q̇). N = the number of joints when known at compile
// time (6), else Eigen::Dynamic. Each RK4 step is written per element in the
// order Eigen evaluated it when this was Eigen vector algebra (the scalar results are
// unchanged by the extraction: tests/simulator's golden comparisons).
template <int N, class T = double>
class Plant {
 public:
  using Vector = PlantVector<T>;
  using Matrix = PlantMatrix<T>;
  using Mask = LaneMask<T>;

  Plant(const RobotDynamics& dynamics, const FrictionOptions& friction, const JointVector& armature)
      : dynamics_(dynamics),
        friction_(friction),
        armature_(armature),
        n_(N == Eigen::Dynamic ? static_cast<int>(armature.size()) : N),
        solver_(n_) {
    if constexpr (std::is_same_v<T, double>) {
      for (JointVector* v :
           {&b_, &rhs_, &a1_, &a2_, &a3_, &a4_, &q2_, &q3_, &q4_, &v2_, &v3_, &v4_}) {
        v->setZero(n_);
      }
    }
  }

  // q̈ = M⁻¹ (τ − C q̇ − G − F) with M (armature included), b = C q̇ + G given. The lanes where
  // M is not positive definite are returned (double: true = not).
  Mask acceleration_from(const Matrix& M, const Vector& b, const Vector& qd, const Vector& tau,
                         Vector& qdd) {
    for (int i = 0; i < n_; ++i) rhs_(i) = tau(i) - b(i);
    if (friction_.plant) {
      friction_lanes<T>(dynamics_, qd, n_, friction_.velocity_scale, f_);
      for (int i = 0; i < n_; ++i) rhs_(i) -= f_(i);
    }
    return solver_.solve(M, rhs_, qdd);
  }

  Mask acceleration(const Vector& q, const Vector& qd, const Vector& tau, Vector& qdd) {
    DynamicsCall<T>::mass_and_bias(dynamics_, q, qd, M_, b_);
    T* m = M_.data();
    for (int i = 0; i < n_; ++i) m[i + i * n_] += armature_(i);
    return acceleration_from(M_, b_, qd, tau, qdd);
  }

  // One RK4 step of length dt; `first` (optional) is q̈ at the current state, already known.
  // Returns the lanes that failed (double: true = failed, and the state is then partly
  // updated); a batch always completes the step, failed lanes with garbage.
  Mask rk4(Vector& q, Vector& qd, const Vector& tau, double dt, const Vector* first) {
    Mask failed(false);
    if (first != nullptr) {
      a1_ = *first;
    } else {
      failed = acceleration(q, qd, tau, a1_);
      if (stop(failed)) return failed;
    }
    const double half = 0.5 * dt;
    for (int i = 0; i < n_; ++i) {
      q2_(i) = q(i) + half * qd(i);
      v2_(i) = qd(i) + half * a1_(i);
    }
    failed = merge(failed, acceleration(q2_, v2_, tau, a2_));
    if (stop(failed)) return failed;
    for (int i = 0; i < n_; ++i) {
      q3_(i) = q(i) + half * v2_(i);
      v3_(i) = qd(i) + half * a2_(i);
    }
    failed = merge(failed, acceleration(q3_, v3_, tau, a3_));
    if (stop(failed)) return failed;
    for (int i = 0; i < n_; ++i) {
      q4_(i) = q(i) + dt * v3_(i);
      v4_(i) = qd(i) + dt * a3_(i);
    }
    failed = merge(failed, acceleration(q4_, v4_, tau, a4_));
    if (stop(failed)) return failed;
    const double sixth = dt / 6.0;
    for (int i = 0; i < n_; ++i) {
      const T v1 = qd(i);
      q(i) += sixth * (((v1 + 2.0 * v2_(i)) + 2.0 * v3_(i)) + v4_(i));
      qd(i) += sixth * (((a1_(i) + 2.0 * a2_(i)) + 2.0 * a3_(i)) + a4_(i));
    }
    return failed;
  }

 private:
  static Mask merge(const Mask& a, const Mask& b) {
    if constexpr (std::is_same_v<T, double>) {
      return a || b;
    } else {
      return a | b;
    }
  }
  static bool stop(const Mask& failed) {
    if constexpr (std::is_same_v<T, double>) {
      return failed;
    } else {
      return false;  // lanes are independent: finish the step, the caller masks
    }
  }

  const RobotDynamics& dynamics_;
  FrictionOptions friction_;
  JointVector armature_;
  int n_;
  Matrix M_;
  Vector b_, f_, rhs_, a1_, a2_, a3_, a4_, q2_, q3_, q4_, v2_, v3_, v4_;
  SpdSolver<N, T> solver_;
};

}  // namespace fopid::detail
