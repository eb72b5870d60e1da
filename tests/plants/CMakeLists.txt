odilab_add_gtest(test_plants
  SOURCES
    test_double_integrator.cpp
    test_sensor.cpp
  LIBS odilab::plants)
