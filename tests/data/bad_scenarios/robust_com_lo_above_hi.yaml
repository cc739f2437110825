# expect: robust.samples.payload_com[2]: lo > hi
model: planar_2r.urdf
trajectory: {q_init: [0, 0], q_fin: [1, 0.5], duration: 1.5}
horizon: 2.0
limits: {effort: [60, 30]}
robust: {samples: {count: 4, payload_com: [[0, 0.1], [0, 0], [0.2, 0.1]]}}
