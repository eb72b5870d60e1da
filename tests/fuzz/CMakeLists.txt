# One fuzz target per parser (docs/design.md, "Sanitizers and fuzzing"). Each fuzz_NAME.cpp
# defines LLVMFuzzerTestOneInput. With ODILAB_FUZZ (clang) it links libFuzzer's main and
# scripts/fuzz runs it; otherwise it links replay_main.cpp. Either way a ctest test feeds it
# every file of corpus/NAME/ once, so that crashes found and fixed stay fixed.
function(odilab_add_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(ODILAB_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_test(NAME fuzz.${name}.corpus COMMAND fuzz_${name} -runs=0 ${corpus})
  else()
    add_executable(fuzz_${name} fuzz_${name}.cpp replay_main.cpp)
    add_test(NAME fuzz.${name}.corpus COMMAND fuzz_${name} ${corpus})
  endif()
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_LIBS})
  odilab_set_warnings(fuzz_${name})
endfunction()

odilab_add_fuzz_target(grid LIBS odilab::core)
odilab_add_fuzz_target(sweep_ini LIBS odilab::studies odilab::core)
odilab_add_fuzz_target(qp_text LIBS odilab::controller odilab::core)
odilab_add_fuzz_target(urdf LIBS odilab::plants odilab::core)
odilab_add_fuzz_target(bound_schedule LIBS odilab::studies odilab::core)
odilab_add_fuzz_target(sweep_journal LIBS odilab::studies odilab::core)
