# structural_response: the drag study's canal flow against the elastic plate (coupling/).
# structural_response_app holds everything but main (the tests use it). It reuses the drag study's
# parameter handling, VTK particle writer and result files (drag_study_app, drag_rules), the canal
# scene (canal_scene) and the coupling (coupling -> dem, structure).
add_library(structural_response_app STATIC response_parameters.cpp response_analysis.cpp
            response_run.cpp)
target_include_directories(structural_response_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(structural_response_app
  PRIVATE STRUCTURAL_RESPONSE_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_structural_response.py")
target_link_libraries(structural_response_app PUBLIC drag_study_app coupling canal_scene drag_rules)

add_executable(structural_response main.cpp)
target_link_libraries(structural_response PRIVATE structural_response_app Boost::program_options)
