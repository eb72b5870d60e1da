# An ankle bushing on a robot whose feet touch nothing.
robot: jvrc1
t_end: 0.05
contacts:
  model: none
  ankle_flexibility: 1
tasks:
  - {type: posture, weight: 0.1}
