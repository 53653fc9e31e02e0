# drag_study: the paper's canal study (run loop, measurements, reduction, outputs) over the
# libraries of apps/common. drag_study_app holds everything but main (the tests use it).
add_library(drag_study_app STATIC study_scene.cpp study_run.cpp study_sampling.cpp
            study_checkpoint.cpp study_analysis.cpp study_output.cpp study_sweep.cpp)
target_include_directories(drag_study_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(drag_study_app
  PRIVATE DRAG_STUDY_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_drag_study.py")
target_link_libraries(drag_study_app PUBLIC study_parameters canal_scene paper_rules results_io inflow
  vtk_output build_info processes)

# flow_rule: the flow model's independent check (drag_study --flow-rule: a periodic rough incline,
# Pouliquen's h_stop and flow rule). Depends on dem and apps/common only (no deal.II).
add_library(flow_rule STATIC flow_rule_fit.cpp flow_rule_layer.cpp flow_rule_run.cpp)
target_include_directories(flow_rule PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(flow_rule
  PRIVATE FLOW_RULE_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_flow_rule.py")
target_link_libraries(flow_rule PUBLIC canal_scene results_io build_info OpenMP::OpenMP_CXX Boost::headers)

add_executable(drag_study main.cpp)
target_link_libraries(drag_study PRIVATE drag_study_app flow_rule Boost::program_options)
