# structural_response: the drag study's canal flow against the elastic plate (coupling/).
# structural_response_app holds everything but main (the tests use it). It shares the canal
# study's parameters, the canal scene, the paper's rules, the result files and the VTK writers
# with drag_study through apps/common, and the coupling (coupling -> dem, structure).
add_library(structural_response_app STATIC response_parameters.cpp response_analysis.cpp
            response_scene.cpp response_loop.cpp response_sampling.cpp response_checkpoint.cpp
            response_reduction.cpp response_output.cpp response_run.cpp response_replay.cpp)
target_include_directories(structural_response_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(structural_response_app
  PRIVATE STRUCTURAL_RESPONSE_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_structural_response.py")
target_link_libraries(structural_response_app PUBLIC study_parameters coupling canal_scene
  paper_rules results_io vtk_output build_info)

add_executable(structural_response main.cpp)
target_link_libraries(structural_response PRIVATE structural_response_app processes Boost::program_options)
