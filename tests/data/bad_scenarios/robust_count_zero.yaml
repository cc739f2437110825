# expect: robust.samples.count: expected an integer in 1..4096
model: planar_2r.urdf
trajectory: {q_init: [0, 0], q_fin: [1, 0.5], duration: 1.5}
horizon: 2.0
limits: {effort: [60, 30]}
robust: {samples: {count: 0, payload_mass: [0, 1]}}
