# The robust objective on tune_quick's planar 2R arm (2 s, torque limits [60, 30] N·m): the
# tuner minimises the mean J over 7 plants — the nominal one, two payloads, link masses ±20 %
# and 2 plants drawn from the seed (payload, masses, friction). The controller keeps the
# nominal model. Small and fast for the tests and a smoke run of the robust tuner; keys in
# scenarios/README.md and docs/tuner.md ("Robust objective").
name: robust_quick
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
friction: {plant: true, compensate: true}
seed: 7
divergence: {error_bound: 10.0, penalty: 1.0e6}
robust:
  aggregate: mean
  variants:
    - {name: nominal}
    - {name: payload_1kg, mismatch: {payload_mass: 1.0}}
    - {name: payload_2kg, mismatch: {payload_mass: 2.0, payload_com: [0.05, 0.0, 0.0]}}
    - {name: links_+20%, mismatch: {link_mass_scale: 1.2}}
    - {name: links_-20%, mismatch: {link_mass_scale: 0.8, friction_scale: 1.5}}
  samples:
    count: 2
    seed: 11
    payload_mass: [0.0, 2.0]           # kg, uniform
    link_mass_scale: [0.8, 1.2]        # per link, uniform and independent
    friction_scale: [0.5, 2.0]         # per joint, uniform and independent
