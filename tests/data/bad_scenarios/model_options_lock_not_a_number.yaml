# expect: model_options.lock.joint_2: not a number: 'fast'
model: planar_2r.urdf
model_options:
  lock: {joint_2: fast}
trajectory: {q_init: [0.0], q_fin: [1.0], duration: 1.0}
horizon: 2.0
