# drag_study: the paper's canal study (parameters, run loop, measurements, outputs).
# drag_study_app holds everything but main (so the tests can check the parameter handling).
# Links deal.II (ParameterHandler only), VTK (XML writers), Boost.program_options (CLI).
add_subdirectory(lib)

if(NOT TARGET ${DEAL_II_TARGET_RELEASE})
  include(${DEAL_II_TARGET_CONFIG})
endif()

add_library(drag_study_app STATIC parameters.cpp study.cpp vtk_output.cpp)
target_include_directories(drag_study_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(drag_study_app SYSTEM PUBLIC ${DEAL_II_INCLUDE_DIRS})
target_compile_definitions(drag_study_app PUBLIC ${DEAL_II_USER_DEFINITIONS}
  PRIVATE DRAG_STUDY_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_drag_study.py")
target_link_libraries(drag_study_app PUBLIC canal_scene drag_rules ${DEAL_II_TARGET_RELEASE}
  VTK::IOXML VTK::CommonCore VTK::CommonDataModel)
# vtkZLibDataCompressor lives in IOCore, a dependency of IOXML (not among the top-level components)
if(TARGET VTK::IOCore)
  target_link_libraries(drag_study_app PUBLIC VTK::IOCore)
endif()

add_executable(drag_study main.cpp)
target_link_libraries(drag_study PRIVATE drag_study_app Boost::program_options)
