# common: what both apps use (scene, parameters, paper rules, result and VTK files). Then one
# folder per app; an app never includes or links a file of another app.
add_subdirectory(common)
foreach(app drag_study structural_response)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${app}/CMakeLists.txt)
    add_subdirectory(${app})
  endif()
endforeach()
