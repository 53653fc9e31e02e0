# drag_study: the paper's canal study (run loop, measurements, reduction, outputs) over the
# libraries of apps/common. drag_study_app holds everything but main (the tests use it).
add_library(drag_study_app STATIC study_scene.cpp study_run.cpp study_sampling.cpp
            study_checkpoint.cpp study_analysis.cpp study_output.cpp study_sweep.cpp)
target_include_directories(drag_study_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(drag_study_app
  PRIVATE DRAG_STUDY_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_drag_study.py")
target_link_libraries(drag_study_app PUBLIC study_parameters canal_scene paper_rules results_io
  vtk_output build_info)

add_executable(drag_study main.cpp)
target_link_libraries(drag_study PRIVATE drag_study_app Boost::program_options)
