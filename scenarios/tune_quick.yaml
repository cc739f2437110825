# A cheap scenario for the tuner's tests and smoke runs: the planar 2R arm, 2 s horizon, an
# initial offset and torque limits low enough that large gains saturate. Keys: README.md.
name: tune_quick
model: planar_2r.urdf
trajectory:
  q_init: [0.0, 0.0]
  q_fin: [1.0, 0.5]
  duration: 1.5
initial_offset: 0.05
horizon: 2.0
control_period: 0.001
integration_step: 0.001
limits:
  effort: [60, 30]
gains: {kp: 131.1, ki: 155, kd: 200, lambda: 0.106, mu: 0.99}
operator:
  method: soe
  definition: caputo
  derivative_input: velocity
friction: {plant: false, compensate: false}
seed: 7
divergence: {error_bound: 10.0, penalty: 1.0e6}
