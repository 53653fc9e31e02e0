# Runs EXE --preset paper --print-parameters into OUT and fails unless OUT equals DOC byte for
# byte (docs/parameters/*.prm; scripts/gen_parameter_docs regenerates them).
execute_process(COMMAND ${EXE} --preset paper --print-parameters OUTPUT_FILE ${OUT}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${EXE} --print-parameters failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT} ${DOC} RESULT_VARIABLE differ)
if(NOT differ EQUAL 0)
  message(FATAL_ERROR "${DOC} differs from ${EXE}'s --print-parameters (${OUT}): run "
                      "scripts/gen_parameter_docs and commit the result")
endif()
