# Tests of the apps' libraries (apps/common and the apps' own; this folder is only added when
# AVAL_WITH_DEALII is ON).
aval_add_test(NAME app_test_paper_rules SOURCES test_paper_rules.cpp LIBS paper_rules results_io
              LABELS app)

# The canal scene builder and the canal study's parameter handling (apps/common).
aval_add_test(NAME app_test_canal_scene SOURCES test_canal_scene.cpp
              LIBS canal_scene study_parameters LABELS app)

# The structural-response app (apps/structural_response): parameters, dynamic amplification on a
# synthetic load history, and a tiny coupled canal run.
if(TARGET structural_response_app)
  aval_add_test(NAME app_test_structural_response SOURCES test_structural_response.cpp
                LIBS structural_response_app LABELS app)
endif()
