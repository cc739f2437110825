# expect: robust.alpha: only the cvar aggregate has an alpha
model: planar_2r.urdf
trajectory: {q_init: [0, 0], q_fin: [1, 0.5], duration: 1.5}
horizon: 2.0
limits: {effort: [60, 30]}
robust: {aggregate: mean, alpha: 0.9, variants: [{name: a}]}
