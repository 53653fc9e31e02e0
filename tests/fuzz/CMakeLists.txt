# Fuzz targets of the readers (docs/reliability.md, fuzzing): each fuzz_<name>.cpp defines
# LLVMFuzzerTestOneInput over one reader, and its committed corpus is corpus/<name>/.
#   Normal build (gcc or clang): fuzz_<name>_replay = the target + replay_main.cpp, and the CTest
#     test Fuzz<Reader>Corpus (label fuzz) replays the corpus through it. The dem-only target
#     also replays in the sanitizer build (AVAL_SANITIZE=ON, AVAL_WITH_DEALII=OFF).
#   AVAL_FUZZ=ON (clang only, e.g. CMAKE_CXX_COMPILER=clang++-14): fuzz_<name> is a libFuzzer
#     binary, -fsanitize=fuzzer,address,undefined, and the project's libraries get
#     -fsanitize=fuzzer-no-link,address,undefined (coverage and the same sanitizers); the same
#     CTest tests then replay the corpus through it (-runs=0).
option(AVAL_FUZZ "Build the fuzz targets as libFuzzer binaries (clang only)" OFF)

set(FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
if(AVAL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "AVAL_FUZZ=ON needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  # coverage and sanitizers in the code the readers run (what a fuzz target links)
  foreach(lib dem canal_scene study_parameters paper_rules results_io vtk_output structure
              coupling structural_response_app drag_study_app)
    if(TARGET ${lib})
      target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${FUZZ_SANITIZERS})
    endif()
  endforeach()
endif()

# aval_add_fuzz_target(<name> <Reader> LIBS <targets>): fuzz_<name>.cpp, test Fuzz<Reader>Corpus
function(aval_add_fuzz_target name reader)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(AVAL_FUZZ)
    set(exe fuzz_${name})
    add_executable(${exe} fuzz_${name}.cpp)
    target_compile_options(${exe} PRIVATE -fsanitize=fuzzer ${FUZZ_SANITIZERS})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer ${FUZZ_SANITIZERS})
    set(args -runs=0 -rss_limit_mb=2048 -malloc_limit_mb=1024 ${corpus})
  else()
    set(exe fuzz_${name}_replay)
    add_executable(${exe} fuzz_${name}.cpp replay_main.cpp)
    set(args ${corpus})
  endif()
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${exe} PRIVATE ${F_LIBS})
  add_test(NAME Fuzz${reader}Corpus COMMAND ${exe} ${args})
  set_tests_properties(Fuzz${reader}Corpus PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

# the engine's checkpoint (dem only: also in the sanitizer build without deal.II)
aval_add_fuzz_target(dem_checkpoint DemCheckpoint LIBS dem)
if(NOT AVAL_FUZZ)
  # the reader bugs the fuzzers found, as unit tests (FuzzFindings.*)
  aval_add_test(NAME fuzz_findings SOURCES test_fuzz_findings.cpp LIBS dem LABELS "fuzz;dem")
  target_include_directories(fuzz_findings PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # writes the valid seed checkpoint of corpus/dem_checkpoint (not a test)
  add_executable(make_dem_checkpoint_seed make_dem_checkpoint_seed.cpp)
  target_include_directories(make_dem_checkpoint_seed PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(make_dem_checkpoint_seed PRIVATE dem)
endif()

# the apps' parameter files (deal.II ParameterHandler)
if(AVAL_WITH_DEALII)
  if(TARGET study_parameters)
    aval_add_fuzz_target(study_parameters StudyParameters LIBS study_parameters)
  endif()
  set(response_prm ${PROJECT_SOURCE_DIR}/apps/structural_response/response_parameters.cpp)
  if(AVAL_FUZZ AND TARGET study_parameters AND EXISTS ${response_prm})
    # the reader's own sources only (its library would bring the coupling and the FE code,
    # which the reader does not run, into a long sanitizer build)
    aval_add_fuzz_target(response_parameters ResponseParameters LIBS study_parameters)
    target_sources(fuzz_response_parameters PRIVATE ${response_prm}
                   ${PROJECT_SOURCE_DIR}/structure/src/parameters.cpp)
    target_include_directories(fuzz_response_parameters PRIVATE
      ${PROJECT_SOURCE_DIR}/apps/structural_response ${PROJECT_SOURCE_DIR}/structure/include
      ${PROJECT_SOURCE_DIR}/coupling/include)
  elseif(NOT AVAL_FUZZ AND TARGET structural_response_app)
    aval_add_fuzz_target(response_parameters ResponseParameters LIBS structural_response_app)
  endif()
endif()
