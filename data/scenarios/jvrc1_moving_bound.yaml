# jvrc1_moving_bound: the seed paper's moving distance bound (Fig. 6) on JVRC-1. Standing on
# welded feet with the arms hanging (forearms 61 mm from the waist, PELVIS_S), posture targets
# for both shoulder rolls push the forearms towards the waist (the task alone would bring them
# to about 6 mm). The distance bound delta_min(t) starts at 9 cm, violated by 29 mm at t = 0,
# holds, falls to 4 cm and rises to 8 cm: the distance must follow delta_min without a failed QP
# whenever delta_min is above what the task alone reaches. Encoder noise, finite-difference
# velocities at 200 Hz. Every formulation compared (docs/studies.md, "jvrc1_moving_bound").
#   odilab study jvrc1_moving_bound [--out DIR]
description: JVRC-1 pushes both forearms towards the waist against a moving distance bound that starts violated (every formulation, encoder noise)
robot: jvrc1
dt: 0.005
t_end: 4

contacts:
  model: weld

initial_state:
  q: {R_SHOULDER_R: 0, L_SHOULDER_R: 0}

# The seed paper's collision parameters (h_d = 0.04 m, xi = 1.2, phi_p = phi_v = 0.5 / h_d); the
# joint rows use the same numbers in rad.
formulation: adaptive
formulations:
  adaptive: {xi: 1.2, h_d: 0.04, phi_p: 12.5, phi_v: 12.5, kv_min: 0.01, kv_max: 1000}
  damper: {alpha: 20, h_i: 0.04}
  damper-auto: {h_i: 0.04, offset: 0}
  viability: {h_d: 0.04, a_dec: 0}
  cbf: {p1: 10, p2: 10, h_d: 0.04}

tasks:
  - type: com
    name: com
    weight: 1
    stiffness: 9
  - type: posture
    name: posture
    weight: 0.1
    stiffness: 9
    target: {R_SHOULDER_R: 0.15, L_SHOULDER_R: -0.15}

constraints:
  - type: collision
    name: collision
    links: [R_ELBOW_P_S, L_ELBOW_P_S]
    with: PELVIS_S
    # [s]:[m] knots: 9 cm until 1 s, down to 4 cm at 2 s, held, up to 8 cm at 3 s, held.
    delta_min: "0:0.09;1:0.09;2:0.04;2.5:0.04;3:0.08"
  - type: joint_position
    name: joint_position
    margin: 0.01

sensor:
  noise_sigma: 1e-4
  velocity: fd

# The torque servo: with the position servo at the preset's 25 Hz (not tuned for JVRC-1) the
# robot's legs drift and fold within 3 s even standing still (docs/studies.md, "Servo").
plant:
  servo: torque
  integrator: cvode-adams
  rtol: 1e-4
  atol: 1e-6

comparison:
  formulation: [all]
