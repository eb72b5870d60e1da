# Unilateral feet whose dynamic friction exceeds the static one.
robot: jvrc1
t_end: 0.05
contacts:
  model: unilateral
  static_friction: 0.5
  dynamic_friction: 0.7
tasks:
  - {type: posture, weight: 0.1}
