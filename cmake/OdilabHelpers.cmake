# ODILAB_SANITIZE: ASan and UBSan on every target of the project (libraries, programs, tests),
# stopping at the first UB report. ODILAB_FUZZ: the same sanitizers plus libFuzzer's coverage
# instrumentation (clang only); the fuzz targets then link libFuzzer's main (tests/fuzz).
if(ODILAB_SANITIZE OR ODILAB_FUZZ)
  set(odilab_sanitizers -fsanitize=address,undefined)
  if(ODILAB_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
      message(FATAL_ERROR "ODILAB_FUZZ needs clang (libFuzzer), e.g. -DCMAKE_CXX_COMPILER=clang++-14")
    endif()
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
  # -O1 after the build type's -O3: it halves the compile time of the instrumented build and
  # keeps the stack traces readable (docs/design.md, "Sanitizers").
  add_compile_options(${odilab_sanitizers} -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1)
  add_link_options(${odilab_sanitizers})
endif()

# odilab_module(NAME) declares the library of one module: target odilab_NAME, exported as
# odilab::NAME, public headers under NAME/include/odilab/NAME/.
function(odilab_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
  if(ODILAB_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

function(odilab_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(odilab_${name} ${ARG_SOURCES})
  add_library(odilab::${name} ALIAS odilab_${name})
  set_target_properties(odilab_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME odilab_${name}
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  target_include_directories(odilab_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(odilab_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  odilab_set_warnings(odilab_${name})
  install(TARGETS odilab_${name} EXPORT odilabTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# odilab_add_gtest(NAME SOURCES ... LIBS ...) builds one test program and registers its tests.
function(odilab_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE ODILAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ODILAB_BINARY_DIR="${PROJECT_BINARY_DIR}")
  odilab_set_warnings(${name})
  if(ODILAB_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12's -Wmaybe-uninitialized gives false positives under -fsanitize=address (its manual
    # says so), here inside std::regex's std::function in tests/plants; the normal build keeps it.
    target_compile_options(${name} PRIVATE -Wno-maybe-uninitialized)
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
endfunction()

# odilab_add_benchmark(NAME SOURCES ... LIBS ...) builds one Google Benchmark program.
function(odilab_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark_main)
  odilab_set_warnings(${name})
endfunction()
