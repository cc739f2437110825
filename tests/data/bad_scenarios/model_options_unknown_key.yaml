# expect: model_options.locks: unknown key
model: planar_2r.urdf
model_options: {locks: {joint_2: 0.1}}
trajectory: {q_init: [0.0], q_fin: [1.0], duration: 1.0}
horizon: 2.0
