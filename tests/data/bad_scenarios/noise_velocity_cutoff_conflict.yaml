# expect: noise[1].velocity_cutoff: joint 1 is differentiated by an earlier entry with another cut-off (50 Hz)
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
  - {joints: [1], std: 0.001, velocity: differentiated, velocity_cutoff: 50}
  - {joints: [2, 1], std: 0.001, velocity: differentiated, velocity_cutoff: 80}
