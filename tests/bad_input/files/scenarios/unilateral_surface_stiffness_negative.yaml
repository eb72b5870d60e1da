# A negative Hunt-Crossley stiffness.
robot: jvrc1
t_end: 0.05
contacts:
  model: unilateral
  surface_stiffness: -5e7
tasks:
  - {type: posture, weight: 0.1}
