# The paper's FANUC M-710iC/70 task (scenarios/paper.yaml: trajectory, limits, disturbance,
# noise) with a robust tuning objective: the tuner minimises the CVaR (alpha 0.75: the mean of
# the worst quarter) of J over the nominal plant, two fixed corners and 8 plants drawn from the
# seed with an unknown payload of 0-35 kg and every link mass within ±20 %. The controller
# keeps the nominal model. 11 plants: a tuning costs 11 times the nominal one (docs/tuner.md,
# "Robust objective"). Keys: scenarios/README.md.
name: paper_robust
model: fanuc_m710ic70.urdf   # found in the repository's models/

trajectory:                  # eq. (24), quintic rest-to-rest
  # The paper's vectors (ARTE DH convention):
  #   q_init = [-pi/2, 0, -pi/2, -pi/2, -pi/2, -pi/2] rad
  #   q_fin  = [0, pi/4, 0, pi/2, pi/2, pi/2] rad
  # mapped to the URDF convention with q_urdf = s .* (q_arte - o) (models/README.md):
  q_init: [0.0, 0.0, -1.5707963267948966, 1.5707963267948966, 1.5707963267948966, 1.5707963267948966]
  q_fin: [1.5707963267948966, -0.7853981633974483, 0.0, -1.5707963267948966, -1.5707963267948966, -1.5707963267948966]
  duration: 10.0             # T_f, s

initial_offset: 0.1          # [choice] q(0) = q_init + 0.1 rad on every joint
horizon: 10.0                # s, = T_f (Figs. 5–11 end at 10 s)
control_period: 0.001        # s
integration_step: 0.001      # s, RK4

limits:
  effort: [1000, 800, 500, 500, 100, 100]   # N·m, eq. (23)

gains: {kp: 131.1, ki: 155, kd: 200, lambda: 0.106, mu: 0.99}   # Table 2

operator:
  method: soe                # product quadrature with sum-of-exponentials memory
  definition: caputo
  derivative_input: velocity # D^mu e = I^(1-mu) of the measured e-dot

friction:                    # [choice] off: the paper's inertial set (ARTE) has no friction, and
  plant: false               # with the URDF's estimated friction the bare wrist (J6 = 0.0014
  compensate: false          # kg·m², no rotor inertia) is too stiff for a 1 ms loop; see
  velocity_scale: 0.01       # paper_friction.yaml (friction + armature)

disturbances:                # section 4.2.1: impulse at t = 5 s
  - type: pulse
    start: 5.0
    width: 0.05              # [choice] s
    torque: [200, 160, 100, 0, 0, 0]   # [choice] N·m, 20 % of the limits on joints 1-3

noise:                       # section 4.2.2: sensor noise on joint 1, 5–7 s
  - joints: [1]
    std: 0.005               # [choice] rad, stationary standard deviation
    start: 5.0
    end: 7.0
    cutoff_hz: 50            # [choice] first-order band limiting

seed: 2023
divergence: {error_bound: 10.0, penalty: 1.0e6}
output: {decimation: 10}     # trajectory.csv every 10 ms

robust:
  aggregate: cvar
  alpha: 0.75                # the tail: the worst (1 − 0.75) · 11 = 2.75 plants
  variants:
    - {name: nominal}
    - {name: payload_35kg, mismatch: {payload_mass: 35.0, payload_com: [0.0, 0.0, 0.1]}}
    - {name: links_+20%, mismatch: {link_mass_scale: 1.2}}
  samples:
    count: 8
    seed: 2023
    payload_mass: [0.0, 35.0]                          # kg, uniform
    payload_com: [[0.0, 0.0], [0.0, 0.0], [0.0, 0.2]]  # m, tool frame, uniform per axis
    link_mass_scale: [0.8, 1.2]                        # per link, uniform and independent
