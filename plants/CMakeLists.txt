# odilab::plants: continuous-time plants stepped under a zero-order hold: the constraint-space
# double integrator and the sensor models, and robots read from URDF files as merged
# kinematic trees.
odilab_add_module(plants
  SOURCES
    src/double_integrator.cpp
    src/sensor.cpp
    src/urdf_loader.cpp
    src/kinematic_tree.cpp
    src/tree_kinematics.cpp
  PUBLIC_DEPS odilab::core Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt urdfdom::urdfdom_model)

# Robots shipped with odilab (plants/models/): installed for users who have nothing else.
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/odilab/models)
