# expect: robust.samples.link_mass_scale: lo > hi
model: planar_2r.urdf
trajectory: {q_init: [0, 0], q_fin: [1, 0.5], duration: 1.5}
horizon: 2.0
limits: {effort: [60, 30]}
robust: {samples: {count: 4, seed: 1, link_mass_scale: [1.2, 0.8]}}
