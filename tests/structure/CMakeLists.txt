# Verification of structure/ against analytic values (Timoshenko beam, natural frequency,
# energy balance, load resultants, damping decrement) and its input checks.
foreach(name test_static_cantilever test_dynamics test_loads_and_input test_modes_and_stress)
  aval_add_test(NAME structure_${name} SOURCES ${name}.cpp LIBS structure LABELS structure)
endforeach()
aval_add_test(NAME structure_test_generalized_alpha SOURCES test_generalized_alpha.cpp
              LIBS structure Eigen3::Eigen LABELS structure)
