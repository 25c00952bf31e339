# Smoke tests of autopose_pose, run by ctest (MODE = refuse | screenshot | bad_rounds | bad_option).
#  refuse:     the Kinect frame (head to chest) must be refused: exit 1, no output written.
#  screenshot: a whole-body scan is posed and the -screenshot PNG is written and not blank
#              (a blank render compresses to a few kB; a coloured body is far larger).
#  bad_rounds: -rounds -1 is refused before any work: exit 1, a message naming -rounds, no output.
#  bad_option: the same for ${OPTION} ${VALUE} (e.g. -scale 0, -detail -1, -anchor_points 0).
file(REMOVE "${OUT}" "${PNG}")
if(MODE STREQUAL "bad_option")
  execute_process(COMMAND "${TOOL}" "${TEMPLATE}" "${SCAN}" "${OUT}" ${OPTION} ${VALUE} RESULT_VARIABLE rc
                  OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 1 OR EXISTS "${OUT}" OR NOT err MATCHES "${OPTION}")
    message(FATAL_ERROR "autopose_pose ${OPTION} ${VALUE}: exit ${rc} (expected 1 with a message naming ${OPTION}), "
                        "output written: ${OUT}\n${out}\n${err}")
  endif()
elseif(MODE STREQUAL "bad_rounds")
  execute_process(COMMAND "${TOOL}" "${TEMPLATE}" "${SCAN}" "${OUT}" -rounds -1 RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(NOT rc EQUAL 1 OR EXISTS "${OUT}" OR NOT err MATCHES "-rounds")
    message(FATAL_ERROR "autopose_pose -rounds -1: exit ${rc} (expected 1), output written: ${OUT}\n${out}\n${err}")
  endif()
elseif(MODE STREQUAL "refuse")
  execute_process(COMMAND "${TOOL}" "${TEMPLATE}" "${SCAN}" "${OUT}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0)
    message(FATAL_ERROR "autopose_pose accepted ${SCAN} (exit 0); expected a refusal.\n${out}\n${err}")
  endif()
  if(EXISTS "${OUT}")
    message(FATAL_ERROR "autopose_pose refused but wrote ${OUT}")
  endif()
  if(NOT err MATCHES "Refused")
    message(FATAL_ERROR "no 'Refused' message:\n${err}")
  endif()
else()
  execute_process(COMMAND "${TOOL}" "${TEMPLATE}" "${SCAN}" "${OUT}" -screenshot "${PNG}" RESULT_VARIABLE rc
                  OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT EXISTS "${OUT}" OR NOT EXISTS "${PNG}")
    message(FATAL_ERROR "autopose_pose failed (exit ${rc}) or wrote no ${OUT} / ${PNG}:\n${out}\n${err}")
  endif()
  file(SIZE "${PNG}" size)
  if(size LESS 20000)
    message(FATAL_ERROR "${PNG} is only ${size} bytes: blank render?")
  endif()
endif()
