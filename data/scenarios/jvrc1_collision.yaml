# jvrc1_collision: the seed paper's humanoid collision experiment (Fig. 4 and 5) on JVRC-1.
# Standing on welded feet with both shoulders stretched out sideways, posture targets for both
# shoulder rolls bring the arms down against the body: each forearm (R_ELBOW_P_S, L_ELBOW_P_S)
# is stopped at delta_min = 6 cm from the waist (PELVIS_S), which the targets alone would bring
# to within 6 mm of it. Encoder noise, velocities by finite difference at 200 Hz. Every
# formulation compared (docs/studies.md, "jvrc1_collision").
#   odilab study jvrc1_collision [--set noise_sigma=0] [--out DIR]
description: JVRC-1 brings both stretched arms down; each forearm stops at 6 cm from the waist (every formulation, encoder noise)
robot: jvrc1
dt: 0.005
t_end: 3

contacts:
  model: weld

initial_state:
  q: {R_SHOULDER_R: -1.2, L_SHOULDER_R: 1.2}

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
    delta_min: 0.06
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
