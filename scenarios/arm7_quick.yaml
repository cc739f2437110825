# A cheap scenario on an arm of seven joints (models/arm_7dof.urdf, not compiled in: the JIT
# compiles its dynamics on first use) for tuner smoke runs and timings on a chain other than the
# Fanuc: a 1.5 s rest-to-rest move under torque limits that bound the tuning (the tuned gains
# reach the 40 N·m of joint 2). Keys: README.md.
name: arm7_quick
model: arm_7dof.urdf
trajectory:
  q_init: [0.0, 0.2, 0.0, -0.5, 0.0, 0.3, 0.0]
  q_fin: [0.6, 0.5, -0.4, -0.1, 0.3, 0.6, 0.5]
  duration: 1.5
initial_offset: 0.03
horizon: 2.0
control_period: 0.001
integration_step: 0.001
limits:
  effort: [40, 40, 30, 30, 10, 10, 5]
gains: {kp: 131.1, ki: 155, kd: 200, lambda: 0.106, mu: 0.99}
operator: {method: soe, definition: caputo, derivative_input: velocity}
friction: {plant: false, compensate: false}
seed: 7
divergence: {error_bound: 10.0, penalty: 1.0e6}
