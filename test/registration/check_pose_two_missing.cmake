# Three labelled (head and feet, both hands against the body) on noisy crossed arms, through the
# tools as the benchmark runs them (doc/posing.md "Two missing limbs at high noise"):
#   autopose_simulate scan.pcd -pose arms_crossed -cameras complete -sigma SIGMA -seed SEED
#     -motion random -motion_seed SEED -points 20000
#   autopose_pose scan.pcd out.ply -truth scan_truth.ply   (the head and feet accepted by default)
# MODE = posed:    the vertex error against the simulator's truth is under the benchmark's failure
#                  line (30 mm mean) and no missing limb is reported unplaced.
# MODE = unplaced: the registration reports a missing limb that no search placed ("no search could
#                  place"), so autopose_pose refuses: exit 1, a message naming a hand, nothing
#                  written; and the report is true: written anyway (-keep_unplaced), the vertex
#                  error is above that line.
file(REMOVE "${SCAN}" "${OUT}")
execute_process(COMMAND "${SIMULATE}" "${SCAN}" -pose arms_crossed -cameras complete -sigma ${SIGMA} -seed ${SEED}
                        -motion random -motion_seed ${SEED} -points 20000
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "autopose_simulate failed (exit ${rc}):\n${out}\n${err}")
endif()
string(REGEX REPLACE "\\.pcd$" "_truth.ply" truth "${SCAN}")
if(MODE STREQUAL "unplaced")
  execute_process(COMMAND "${TOOL}" "${SCAN}" "${OUT}" -truth "${truth}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(all "${out}\n${err}")
  if(rc EQUAL 0 OR EXISTS "${OUT}")
    message(FATAL_ERROR "autopose_pose did not refuse an unplaced limb (exit ${rc}):\n${all}")
  endif()
  if(NOT all MATCHES "Refused: [^\n]*missing limb\\(s\\) [^\n]*(left_hand|right_hand)[^\n]*no search could place")
    message(FATAL_ERROR "the refusal does not name the unplaced hand:\n${all}")
  endif()
  set(keep -keep_unplaced)
endif()
execute_process(COMMAND "${TOOL}" "${SCAN}" "${OUT}" -truth "${truth}" ${keep}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(all "${out}\n${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "autopose_pose failed (exit ${rc}):\n${all}")
endif()
if(NOT all MATCHES "Vertex error against [^\n]*: mean ([0-9.]+) mm")
  message(FATAL_ERROR "no vertex error line in the output:\n${all}")
endif()
set(mean "${CMAKE_MATCH_1}")
message(STATUS "sigma ${SIGMA} mm, seed ${SEED}: vertex mean ${mean} mm")
string(FIND "${all}" "no search could place" unplaced)
if(MODE STREQUAL "posed")
  if(mean GREATER_EQUAL 30)
    message(FATAL_ERROR "vertex mean ${mean} mm, not under 30 mm:\n${all}")
  endif()
  if(NOT unplaced EQUAL -1)
    message(FATAL_ERROR "an unplaced limb was reported on a pose under 30 mm:\n${all}")
  endif()
else()
  if(unplaced EQUAL -1)
    message(FATAL_ERROR "no unplaced limb reported (vertex mean ${mean} mm):\n${all}")
  endif()
  if(mean LESS 30)
    message(FATAL_ERROR "an unplaced limb was reported but the pose is under 30 mm (${mean} mm):\n${all}")
  endif()
endif()
