find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(core)
add_subdirectory(analysis)
add_subdirectory(controller)
add_subdirectory(plants)
add_subdirectory(studies)
add_subdirectory(notebooks)
add_subdirectory(cli)
add_subdirectory(fuzz)

# find_package(odilab) from an installed tree, as a downstream project would use it. Not with
# sanitizers: the consumer is built without them and cannot link the instrumented libraries.
if(NOT ODILAB_SANITIZE AND NOT ODILAB_FUZZ)
  add_test(NAME install.find_package COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/run.sh ${PROJECT_BINARY_DIR})
endif()
