# expect: trajectory: missing
model: fanuc_m710ic70.urdf
horizon: 10.0
