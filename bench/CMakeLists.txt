find_package(benchmark REQUIRED)

add_subdirectory(core)
add_subdirectory(analysis)
add_subdirectory(controller)
add_subdirectory(plants)
add_subdirectory(studies)
add_subdirectory(cli)
