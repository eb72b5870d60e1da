# odilab::plants: continuous-time plants stepped under a zero-order hold (the constraint-space
# double integrator and the sensor models now; Simbody robots from URDF later).
odilab_add_module(plants
  SOURCES
    src/double_integrator.cpp
    src/sensor.cpp
  PUBLIC_DEPS odilab::core Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt)
