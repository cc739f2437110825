# expect: joint 'joint_9': --lock names no joint of this URDF
model: planar_2r.urdf
model_options: {lock: {joint_9: 0.2}}
trajectory: {q_init: [0.0], q_fin: [1.0], duration: 1.0}
horizon: 2.0
