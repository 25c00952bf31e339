# Tests of the tools' shared batch helpers (tools/batch/) and the batch / scale-out recipes.
autopose_add_test(test_batch_helpers SOURCES test_batch_helpers.cpp DEPS autopose_tool_batch autopose_common TIMEOUT 60)
# The scale-out recipes (doc/scale_out.md) on a small simulated batch: GNU Parallel with 2 jobs
# (a cold bundle cache, then a rerun that skips all), and the Slurm array script's two tasks by hand.
if(TARGET autopose_pose AND TARGET autopose_simulate)
  find_program(AUTOPOSE_GNU_PARALLEL parallel)
  if(AUTOPOSE_GNU_PARALLEL)
    add_test(NAME test_scale_out_parallel COMMAND ${CMAKE_COMMAND} -DMODE=parallel -DTOOL=$<TARGET_FILE:autopose_pose>
      -DSIMULATE=$<TARGET_FILE:autopose_simulate> -DPARALLEL=${AUTOPOSE_GNU_PARALLEL}
      -DDIR=${CMAKE_BINARY_DIR}/test_scratch/scale_out_parallel -P ${CMAKE_CURRENT_SOURCE_DIR}/check_scale_out.cmake)
    set_tests_properties(test_scale_out_parallel PROPERTIES TIMEOUT 600)
  else()
    message(WARNING "GNU Parallel not found (Debian package 'parallel', scripts/install_deps.sh): test_scale_out_parallel not built")
  endif()
  add_test(NAME test_scale_out_slurm COMMAND ${CMAKE_COMMAND} -DMODE=slurm -DTOOL=$<TARGET_FILE:autopose_pose>
    -DSIMULATE=$<TARGET_FILE:autopose_simulate> -DSCRIPT=${CMAKE_SOURCE_DIR}/scripts/autopose_slurm_array.sh
    -DDIR=${CMAKE_BINARY_DIR}/test_scratch/scale_out_slurm -P ${CMAKE_CURRENT_SOURCE_DIR}/check_scale_out.cmake)
  set_tests_properties(test_scale_out_slurm PROPERTIES TIMEOUT 600)
endif()
# autopose_pose's batch mode on bad input (refused before any work; an unreadable scan reported as failed).
if(TARGET autopose_pose)
  add_test(NAME test_pose_batch_bad_input COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:autopose_pose>
    -DDIR=${CMAKE_BINARY_DIR}/test_scratch/pose_batch_bad_input -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pose_batch_input.cmake)
  set_tests_properties(test_pose_batch_bad_input PROPERTIES TIMEOUT 120)
endif()
# autopose_pose_sequence (issue 24): the lost-tracking test and state; a 3-frame simulated motion,
# resumability, bad input.
autopose_add_test(test_pose_sequence_tracking SOURCES test_pose_sequence_tracking.cpp
  ${CMAKE_SOURCE_DIR}/tools/autopose_pose_sequence_tracking.cpp ${CMAKE_SOURCE_DIR}/tools/autopose_pose_sequence_evidence.cpp
  DEPS autopose_tool_batch autopose_registration autopose_surface autopose_common TIMEOUT 60)
# A wrong first frame is not tracked confidently (simulated 01_01 frames 60 and 64, against the truth).
autopose_add_test(test_pose_sequence_wrong_start SOURCES test_pose_sequence_wrong_start.cpp
  ${CMAKE_SOURCE_DIR}/tools/autopose_pose_sequence_tracking.cpp ${CMAKE_SOURCE_DIR}/tools/autopose_pose_sequence_evidence.cpp
  DEPS autopose_tool_batch autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 120)
if(TARGET autopose_pose_sequence AND TARGET autopose_simulate)
  add_test(NAME test_pose_sequence_tool COMMAND ${CMAKE_COMMAND} -DSIMULATE=$<TARGET_FILE:autopose_simulate>
    -DTOOL=$<TARGET_FILE:autopose_pose_sequence> -DBVH=/usr/share/assimp/models/BVH/01_01.bvh
    -DDIR=${CMAKE_BINARY_DIR}/pose_sequence_tool -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pose_sequence.cmake)
  set_tests_properties(test_pose_sequence_tool PROPERTIES TIMEOUT 600)
  add_test(NAME test_pose_sequence_bad_input COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:autopose_pose_sequence>
    -DDIR=${CMAKE_BINARY_DIR}/pose_sequence_bad_input -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pose_sequence_bad_input.cmake)
  set_tests_properties(test_pose_sequence_bad_input PROPERTIES TIMEOUT 60)
endif()
