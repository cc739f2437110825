# expect: robust.alpha: missing (cvar needs alpha in (0, 1))
model: planar_2r.urdf
trajectory: {q_init: [0, 0], q_fin: [1, 0.5], duration: 1.5}
horizon: 2.0
limits: {effort: [60, 30]}
robust: {aggregate: cvar, variants: [{name: a}, {name: b, mismatch: {payload_mass: 1}}]}
