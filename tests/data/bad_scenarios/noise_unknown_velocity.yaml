# expect: noise[0].velocity: expected clean or differentiated, got 'estimated'
model: fanuc_m710ic70.urdf
trajectory:
  q_init: [0, 0, -1.5708, 1.5708, 1.5708, 1.5708]
  q_fin: [1.5708, -0.7854, 0, -1.5708, -1.5708, -1.5708]
  duration: 10.0
horizon: 10.0
control_period: 0.001
integration_step: 0.001
gains: {kp: 131.1, ki: 155, kd: 200, lambda: 0.106, mu: 0.99}
noise:
  - {joints: [1], std: 0.001, velocity: estimated}
