# Tests of the apps' own libraries (no deal.II needed by these, but this folder is only added when
# AVAL_WITH_DEALII is ON). drag_rules is normally defined by apps/drag_study/lib through the app's
# CMakeLists; if the app is not there yet, build the library here so its tests still run.
if(NOT TARGET drag_rules)
  add_subdirectory(${PROJECT_SOURCE_DIR}/apps/drag_study/lib ${CMAKE_CURRENT_BINARY_DIR}/drag_rules)
endif()
aval_add_test(NAME app_test_paper_rules SOURCES test_paper_rules.cpp LIBS drag_rules LABELS app)

# The canal scene builder and the drag study's parameter handling (apps/common, apps/drag_study).
if(TARGET canal_scene AND TARGET drag_study_app)
  aval_add_test(NAME app_test_canal_scene SOURCES test_canal_scene.cpp
                LIBS canal_scene drag_study_app LABELS app)
endif()

# The structural-response app (apps/structural_response): parameters, dynamic amplification on a
# synthetic load history, and a tiny coupled canal run.
if(TARGET structural_response_app)
  aval_add_test(NAME app_test_structural_response SOURCES test_structural_response.cpp
                LIBS structural_response_app LABELS app)
endif()
