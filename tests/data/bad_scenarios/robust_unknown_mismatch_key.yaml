# expect: robust.variants[0].mismatch.payload_mas: unknown key
model: planar_2r.urdf
trajectory: {q_init: [0, 0], q_fin: [1, 0.5], duration: 1.5}
horizon: 2.0
limits: {effort: [60, 30]}
robust: {variants: [{name: typo, mismatch: {payload_mas: 1.0}}]}
