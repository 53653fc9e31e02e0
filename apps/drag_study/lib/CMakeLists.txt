# drag_rules: the paper's measurement rules (windows, steady phase, D_c, Cd by eq. 8, Fr by eq. 2)
# and the study's result writers (CSV, summary.json). No deal.II; depends on dem only.
# Used by apps/drag_study/CMakeLists.txt through add_subdirectory(lib).
add_library(drag_rules STATIC paper_rules.cpp results_io.cpp)
target_include_directories(drag_rules PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drag_rules PUBLIC dem)
