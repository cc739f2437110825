# expect: robust.variants[1].mismatch.payload_mass: must be >= 0
model: planar_2r.urdf
trajectory: {q_init: [0, 0], q_fin: [1, 0.5], duration: 1.5}
horizon: 2.0
limits: {effort: [60, 30]}
robust:
  variants:
    - {name: nominal}
    - {name: light, mismatch: {payload_mass: -0.5}}
