# jvrc1_standing: JVRC-1 stands on its two feet under the 200 Hz task-space QP controller, as a
# humanoid would at the start of the seed paper's experiments: unilateral compliant feet with
# Coulomb friction and ankle bushings in the plant (the controller's model knows neither), the
# joint position servo, the centre of mass held over the feet by a CoM task inside the
# conservative support polygon, a posture task for the redundancy, the URDF joint limits and the
# friction cones of both feet. The benchmark of a standing humanoid (bench/studies/
# bench_scenarios.cpp) runs this file; docs/studies.md and docs/benchmarks.md.
#   odilab study jvrc1_standing [--set t_end=1] [--out DIR]
description: JVRC-1 stands on unilateral feet with ankle bushings (CoM and posture tasks, joint limits, CoM in the support polygon, friction cones)
robot: jvrc1
dt: 0.005
t_end: 10

formulation: adaptive
formulations:
  adaptive: {xi: 1.2, h_d: 0.04, phi_p: 12.5, phi_v: 12.5}

contacts:
  model: unilateral
  ankle_flexibility: 1

tasks:
  - type: com
    name: com
    weight: 1
    stiffness: 9
  - type: posture
    name: posture
    weight: 0.01
    stiffness: 4

constraints:
  - type: joint_position
    name: joint_position
    margin: 0.01
  - type: com_polygon
    name: com_polygon
    margin: 0.01

plant:
  servo: position
  integrator: cvode-bdf
