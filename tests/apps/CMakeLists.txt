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

# The drag study's bad inputs (docs/reliability.md's catalogue): refused when read, named.
aval_add_test(NAME app_test_bad_inputs SOURCES test_bad_inputs.cpp
              LIBS study_parameters dem LABELS app)

find_package(Python3 COMPONENTS Interpreter)
# A script test of the drag study: <script> <the drag_study binary> <a scratch folder of its own>;
# further arguments are test properties.
function(drag_study_script_test name script)
  if(Python3_Interpreter_FOUND AND TARGET drag_study)
    add_test(NAME ${name}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${script}
                     $<TARGET_FILE:drag_study> ${CMAKE_CURRENT_BINARY_DIR}/${name}_scratch)
    set_tests_properties(${name} PROPERTIES LABELS app TIMEOUT 600 ${ARGN})
  endif()
endfunction()

# Kill and resume: the drag study killed with SIGKILL at random moments, resumed, ends with the
# uninterrupted run's results bitwise (2 threads); no output file is ever half written.
drag_study_script_test(KillAndResumeDragStudy kill_resume.py RUN_SERIAL TRUE)

# A bad input never touches an earlier results folder (each refused, named, every file kept).
drag_study_script_test(BadInputKeepsEarlierResults bad_input_keeps_results.py)

# The obstacle sweep (fig. 9): cases from one deposit, summary.csv, resume, a bad height refused.
drag_study_script_test(DragStudySweep sweep_resume.py)

# The inflow record and replay in the drag study: every grain enters, the load and h_top of the
# recorded run, a killed replay resumed to the same summary, the refusals.
drag_study_script_test(DragStudyInflowReplay inflow_replay.py)

# The drag study over 2 MPI ranks (apps/common/processes.h): the files one process writes, the
# balances closed over the ranks, one state measured alike on one process and on the ranks.
if(Python3_Interpreter_FOUND AND TARGET drag_study AND AVAL_WITH_MPI)
  add_test(NAME MpiDragStudy.TwoRanksMeasureWhatOneProcessMeasures
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/drag_study_ranks.py
                   ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:drag_study>
                   ${CMAKE_CURRENT_BINARY_DIR}/drag_study_ranks_scratch)
  set_tests_properties(MpiDragStudy.TwoRanksMeasureWhatOneProcessMeasures PROPERTIES
    LABELS "app;mpi" PROCESSORS 2 TIMEOUT 600)
endif()

# scripts/structural_oneway's design sweep over seeds (per plate the median and extremes over the
# recordings, the utilisations), on a stand-in for structural_response.
if(Python3_Interpreter_FOUND)
  add_test(NAME StructuralOnewaySeeds
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/oneway_design_seeds.py
                   ${PROJECT_SOURCE_DIR}/scripts/structural_oneway
                   ${CMAKE_CURRENT_BINARY_DIR}/oneway_design_seeds_scratch)
  set_tests_properties(StructuralOnewaySeeds PROPERTIES LABELS app TIMEOUT 120)
endif()

# The parameter reference in docs/parameters/ is the apps' own --print-parameters output
# (scripts/gen_parameter_docs writes it): a declaration changed without regenerating it fails.
foreach(app drag_study structural_response)
  if(TARGET ${app})
    add_test(NAME ParameterDocsMatch_${app}
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:${app}>
                     -DDOC=${PROJECT_SOURCE_DIR}/docs/parameters/${app}.prm
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${app}_parameters.prm
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_parameter_docs.cmake)
    set_tests_properties(ParameterDocsMatch_${app} PROPERTIES LABELS app)
  endif()
endforeach()

# The inflow record and its replay (apps/common/inflow.h).
aval_add_test(NAME app_test_inflow SOURCES test_inflow.cpp LIBS inflow LABELS app)

# The tank's gate: a slot that holds a bead larger than it and passes a smaller one.
aval_add_test(NAME app_test_gate SOURCES test_gate.cpp LIBS canal_scene LABELS app)
# Its discharge against Beverloo's law (label slow: not in the sanitizer build's run).
aval_add_test(NAME app_test_gate_discharge SOURCES test_gate_discharge.cpp LIBS canal_scene
              LABELS "app;slow")

# The flow-rule check (apps/drag_study/flow_rule.h): its fits, its layer measurement, a thin
# layer flowing and arresting, resume after an interruption.
if(TARGET flow_rule)
  aval_add_test(NAME app_test_flow_rule SOURCES test_flow_rule.cpp LIBS flow_rule LABELS app)
endif()
