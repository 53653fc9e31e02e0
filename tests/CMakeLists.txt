# aval_add_test(NAME <exe> SOURCES <files> LIBS <targets> LABELS <labels>)
# One GoogleTest executable per physics topic; each TEST becomes a CTest test.
function(aval_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${T_NAME} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS "${T_LABELS}")
endfunction()

add_subdirectory(dem)
if(AVAL_WITH_MPI)
  add_subdirectory(mpi)
endif()
if(AVAL_WITH_DEALII)
  foreach(sub structure coupling apps)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
      add_subdirectory(${sub})
    endif()
  endforeach()
endif()

# The readers' fuzz targets: their committed corpora replay as tests Fuzz*Corpus (label fuzz);
# AVAL_FUZZ=ON (clang) builds them as libFuzzer binaries (tests/fuzz/CMakeLists.txt).
add_subdirectory(fuzz)

# Checks on the repository's text (no build needed): no absolute machine path in any tracked
# file, no development-diary word in README.md and the source folders
# (tests/check_repository_text.py).
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  foreach(check machine-paths history-word)
    if(check STREQUAL machine-paths)
      set(name RepositoryTextNoMachinePaths)
    else()
      set(name RepositoryTextNoDevelopmentHistory)
    endif()
    add_test(NAME ${name}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_repository_text.py
                     ${PROJECT_SOURCE_DIR} ${check})
    set_tests_properties(${name} PROPERTIES LABELS "repository")
  endforeach()
endif()
