# common: scene builders shared by the apps (no deal.II). Then one folder per app.
add_subdirectory(common)
foreach(app drag_study structural_response)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${app}/CMakeLists.txt)
    add_subdirectory(${app})
  endif()
endforeach()
