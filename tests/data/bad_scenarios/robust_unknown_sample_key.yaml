# expect: robust.samples.link_scale: unknown key
model: planar_2r.urdf
trajectory: {q_init: [0, 0], q_fin: [1, 0.5], duration: 1.5}
horizon: 2.0
limits: {effort: [60, 30]}
robust: {samples: {count: 2, link_scale: [0.8, 1.2]}}
