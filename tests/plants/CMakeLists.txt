odilab_add_gtest(test_plants
  SOURCES
    test_double_integrator.cpp
    test_sensor.cpp
    test_joint_sensor.cpp
    test_urdf_loader.cpp
    test_kinematic_tree.cpp
    test_simbody_robot_model.cpp
    test_multibody_plant.cpp
    test_servo_reference.cpp
  LIBS odilab::plants)
