# Tests of autopose_registration.
# -- posing --
autopose_add_test(test_invertible_fem SOURCES test_invertible_fem.cpp DEPS autopose_registration TIMEOUT 60)
autopose_add_test(test_newton_solver SOURCES test_newton_solver.cpp DEPS autopose_registration TIMEOUT 60)
autopose_add_test(test_moving_nearest_neighbour SOURCES test_moving_nearest_neighbour.cpp DEPS autopose_registration TIMEOUT 60)
target_include_directories(test_moving_nearest_neighbour PRIVATE ${CMAKE_SOURCE_DIR}/registration/src)  # a private header
# -- template check (issue 21) --
autopose_add_test(test_template_check SOURCES test_template_check.cpp DEPS autopose_registration autopose_common TIMEOUT 120)
# -- a template with its hands 15 mm from its thighs: five extremities over its mesh graph, and it poses (issue 21) --
autopose_add_test(test_template_near_contact SOURCES test_template_near_contact.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 300)
# -- correspondences --
autopose_add_test(test_extrema_correspondence SOURCES test_extrema_correspondence.cpp
  DEPS autopose_registration autopose_common TIMEOUT 120)
# -- posing --
autopose_add_test(test_gradient_flow SOURCES test_gradient_flow.cpp DEPS autopose_registration autopose_common TIMEOUT 120)
# Its public counterpart: the default template posed by the simulator, ground-truth pairs.
autopose_add_test(test_gradient_flow_simulated SOURCES test_gradient_flow_simulated.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 120)
autopose_add_test(test_correspondence_tool SOURCES test_correspondence_tool.cpp DEPS autopose_common TIMEOUT 300)
if(TARGET autopose_correspond)
  add_dependencies(test_correspondence_tool autopose_correspond)
endif()
if(TARGET autopose_simulate)
  add_dependencies(test_correspondence_tool autopose_simulate)  # the partial-labelling scan
endif()
# The doc/example program (VoxelGrid, StatisticalOutlierRemoval -> poseTemplate), built and run on
# ama_bouncing's partial cloud.
add_executable(pose_example ${CMAKE_SOURCE_DIR}/doc/example/pose_example.cpp ${AUTOPOSE_SANITIZER_SOURCES})
target_link_libraries(pose_example PRIVATE autopose_registration autopose_features autopose_surface autopose_common pcl_filters autopose_build_flags)
# doc/example/track_example.cpp: the warm-start tracking loop of doc/sequence.md (built, so that it compiles).
add_executable(track_example ${CMAKE_SOURCE_DIR}/doc/example/track_example.cpp ${AUTOPOSE_SANITIZER_SOURCES})
target_link_libraries(track_example PRIVATE autopose_registration autopose_surface autopose_common autopose_build_flags)
autopose_add_data_test(test_pose_example FILES ama_bouncing/source.obj ama_bouncing/target_pc.obj TIMEOUT 120
  COMMAND $<TARGET_FILE:pose_example> ${AUTOPOSE_DATA_DIR}/ama_bouncing/source.obj
  ${AUTOPOSE_DATA_DIR}/ama_bouncing/target_pc.obj ${CMAKE_BINARY_DIR}/pose_example_posed.ply)
# Smoke runs of autopose_pose (the screenshot one needs a display: scripts/run_tests.sh wraps ctest in xvfb-run).
if(TARGET autopose_pose)
  autopose_add_data_test(test_pose_tool_refuses_kinect FILES ama_bouncing/source.obj kinect_person/person.pcd TIMEOUT 180
    COMMAND ${CMAKE_COMMAND} -DMODE=refuse -DTOOL=$<TARGET_FILE:autopose_pose>
    -DTEMPLATE=${AUTOPOSE_DATA_DIR}/ama_bouncing/source.obj -DSCAN=${AUTOPOSE_DATA_DIR}/kinect_person/person.pcd
    -DOUT=${CMAKE_BINARY_DIR}/pose_tool_kinect.ply -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pose_tool.cmake)
  autopose_add_data_test(test_pose_tool_screenshot FILES ama_bouncing/source.obj ama_bouncing/target_pc.obj TIMEOUT 180
    COMMAND ${CMAKE_COMMAND} -DMODE=screenshot -DTOOL=$<TARGET_FILE:autopose_pose>
    -DTEMPLATE=${AUTOPOSE_DATA_DIR}/ama_bouncing/source.obj -DSCAN=${AUTOPOSE_DATA_DIR}/ama_bouncing/target_pc.obj
    -DOUT=${CMAKE_BINARY_DIR}/pose_tool_out.ply -DPNG=${CMAKE_BINARY_DIR}/pose_tool_out.png
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pose_tool.cmake)
endif()
# Their public stand-in: the main job through the tools and doc/example on the default template and
# a simulated scan (check_pose_simulated.cmake; needs a display, as test_pose_tool_screenshot).
if(TARGET autopose_pose AND TARGET autopose_simulate AND TARGET autopose_template)
  add_test(NAME test_pose_tool_simulated COMMAND ${CMAKE_COMMAND} -DTEMPLATE_TOOL=$<TARGET_FILE:autopose_template>
    -DSIMULATE=$<TARGET_FILE:autopose_simulate> -DTOOL=$<TARGET_FILE:autopose_pose> -DEXAMPLE=$<TARGET_FILE:pose_example>
    -DDIR=${CMAKE_BINARY_DIR}/test_scratch/pose_tool_simulated -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pose_simulated.cmake)
  set_tests_properties(test_pose_tool_simulated PROPERTIES TIMEOUT 300)
endif()
autopose_add_test(test_extrema_default_template SOURCES test_extrema_default_template.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 120)
# Smoke runs of autopose_benchmark_pose (the benchmark itself is run by hand: doc/benchmark_pose.md):
# help exits 0; a missing data folder or a non-Markdown -out exits 1 with a message.
if(TARGET autopose_benchmark_pose)
  add_test(NAME autopose_benchmark_pose_help COMMAND autopose_benchmark_pose -h)
  add_test(NAME autopose_benchmark_pose_bad_data COMMAND autopose_benchmark_pose -data ${CMAKE_BINARY_DIR}/no_such_data)
  add_test(NAME autopose_benchmark_pose_bad_out COMMAND autopose_benchmark_pose -out ${CMAKE_BINARY_DIR}/benchmark.txt)
  set_tests_properties(autopose_benchmark_pose_bad_data autopose_benchmark_pose_bad_out PROPERTIES WILL_FAIL TRUE)
endif()
# -- correspondences: the paper's 4! embedding fit (synthetic, Eigen only) --
autopose_add_test(test_extrema_embedding_fit SOURCES test_extrema_embedding_fit.cpp DEPS autopose_registration TIMEOUT 60)
# -- posing: a bad -rounds value is refused with a message (check_pose_tool.cmake) --
if(TARGET autopose_pose)
  # The inputs are never read (refused before any work): the default template and a scan path that need not exist.
  set(_unread_scan ${CMAKE_BINARY_DIR}/pose_tool_unread_scan.pcd)
  add_test(NAME test_pose_tool_bad_rounds COMMAND ${CMAKE_COMMAND} -DMODE=bad_rounds -DTOOL=$<TARGET_FILE:autopose_pose>
    -DTEMPLATE=default -DSCAN=${_unread_scan}
    -DOUT=${CMAKE_BINARY_DIR}/pose_tool_bad_rounds.ply -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pose_tool.cmake)
  set_tests_properties(test_pose_tool_bad_rounds PROPERTIES TIMEOUT 60)
endif()
# -- posing: the largest preset pose change (arms_raised) through the whole pipeline (issue 7 regression) --
autopose_add_test(test_pose_large_motion SOURCES test_pose_large_motion.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 300)
# -- posing: the similarity pre-alignment's scale (fixed-scale fit, extremity geodesics) --
autopose_add_test(test_pose_scale SOURCES test_pose_scale.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 120)
# -- correspondences: partial labellings (four of five; simulated scans in memory, the Kinect frame) --
autopose_add_test(test_extrema_partial SOURCES test_extrema_partial.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 120)
# -- posing: the final normal offset onto the scan (fitSurfaceDetail) --
autopose_add_test(test_surface_detail SOURCES test_surface_detail.cpp DEPS autopose_registration autopose_common TIMEOUT 60)
# -- posing: bad -scale / -detail / -anchor_points values are refused with a message naming them --
if(TARGET autopose_pose)
  # and an unknown option (a typo of -rigid) or an output in a missing folder, before any work
  foreach(bad "-scale;0" "-detail;-1" "-anchor_points;0" "-rigd;1" "-corr;${CMAKE_BINARY_DIR}/no_such_folder/c.txt")
    list(GET bad 0 option)
    list(GET bad 1 value)
    string(REGEX REPLACE "^-" "" name "${option}")
    add_test(NAME test_pose_tool_bad_${name} COMMAND ${CMAKE_COMMAND} -DMODE=bad_option -DOPTION=${option} -DVALUE=${value}
      -DTOOL=$<TARGET_FILE:autopose_pose> -DTEMPLATE=default -DSCAN=${_unread_scan}
      -DOUT=${CMAKE_BINARY_DIR}/pose_tool_bad_${name}.ply
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pose_tool.cmake)
    set_tests_properties(test_pose_tool_bad_${name} PROPERTIES TIMEOUT 60)
  endforeach()
  # -screenshot without a display: refused before any work (VTK would abort the process at the end)
  add_test(NAME test_pose_tool_no_display COMMAND ${CMAKE_COMMAND} -DMODE=bad_option -DOPTION=-screenshot
    -DVALUE=${CMAKE_BINARY_DIR}/pose_tool_no_display.png -DTOOL=$<TARGET_FILE:autopose_pose>
    -DTEMPLATE=default -DSCAN=${_unread_scan}
    -DOUT=${CMAKE_BINARY_DIR}/pose_tool_no_display.ply -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pose_tool.cmake)
  set_tests_properties(test_pose_tool_no_display PROPERTIES TIMEOUT 60 ENVIRONMENT "DISPLAY=")
endif()
# -- posing: left/right undecided -> every variant posed, the least-energy fit kept (ama_bouncing; a
#    simulated BVH frame of the default template without ../shared) --
# (16 posings in all: 230 s wall on the loaded 2-core machine, so a 600 s hang guard.)
autopose_add_test(test_pose_side_hypotheses SOURCES test_pose_side_hypotheses.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 600)
# -- correspondences: where the labelled tips land (the head's crown on tilted simulated heads) --
autopose_add_test(test_extrema_tips SOURCES test_extrema_tips.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 120)
# -- posing tool: figures in the scan's unit, a bad template named, a failed fit not written (ama_bouncing;
#    the default template's simulated walking scan without ../shared) --
if(TARGET autopose_pose)
  autopose_add_test(test_pose_tool_checks SOURCES test_pose_tool_checks.cpp DEPS autopose_simulation autopose_common pcl_io
    TIMEOUT 480)
  target_compile_definitions(test_pose_tool_checks PRIVATE AUTOPOSE_POSE_TOOL="$<TARGET_FILE:autopose_pose>")
  add_dependencies(test_pose_tool_checks autopose_pose)
endif()
# -- correspondences: the speed work changes no result (heap Dijkstra, one thread against all) --
autopose_add_test(test_extrema_graph SOURCES test_extrema_graph.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 120)
# -- posing: roll search of the labelled extremities --
autopose_add_test(test_extremity_roll SOURCES test_extremity_roll.cpp
  DEPS autopose_registration autopose_simulation autopose_common TIMEOUT 60)
# -- correspondences: autopose_benchmark_correspondence smoke runs (the benchmark itself is run by hand:
# doc/benchmark_correspondence.md): help exits 0; a bad -repeat or -threads exits 1 with a message --
if(TARGET autopose_benchmark_correspondence)
  add_test(NAME autopose_benchmark_correspondence_help COMMAND autopose_benchmark_correspondence -h)
  add_test(NAME autopose_benchmark_correspondence_bad_repeat COMMAND autopose_benchmark_correspondence -repeat 0)
  add_test(NAME autopose_benchmark_correspondence_bad_threads COMMAND autopose_benchmark_correspondence -threads 0)
  set_tests_properties(autopose_benchmark_correspondence_bad_repeat autopose_benchmark_correspondence_bad_threads
    PROPERTIES WILL_FAIL TRUE)
endif()
# -- posing: missing-limb search (the extremity a partial labelling lacks) --
autopose_add_test(test_missing_limb SOURCES test_missing_limb.cpp
  DEPS autopose_registration autopose_simulation autopose_common TIMEOUT 60)
# -- posing: one arm missing, posed also without its mirror's label (doc/posing.md "Two missing limbs") --
autopose_add_test(test_missing_limb_mirror SOURCES test_missing_limb_mirror.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 120)
# -- posing: three labelled on noisy crossed arms through the tools (labels-only pose, unplaced limbs;
#    doc/posing.md "Two missing limbs at high noise"; check_pose_two_missing.cmake) --
if(TARGET autopose_pose AND TARGET autopose_simulate)
  add_test(NAME test_pose_two_missing_posed COMMAND ${CMAKE_COMMAND} -DMODE=posed -DSIGMA=15 -DSEED=203
    -DTOOL=$<TARGET_FILE:autopose_pose> -DSIMULATE=$<TARGET_FILE:autopose_simulate>
    -DSCAN=${CMAKE_BINARY_DIR}/pose_two_missing_posed.pcd -DOUT=${CMAKE_BINARY_DIR}/pose_two_missing_posed.ply
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pose_two_missing.cmake)
  add_test(NAME test_pose_two_missing_unplaced COMMAND ${CMAKE_COMMAND} -DMODE=unplaced -DSIGMA=20 -DSEED=202
    -DTOOL=$<TARGET_FILE:autopose_pose> -DSIMULATE=$<TARGET_FILE:autopose_simulate>
    -DSCAN=${CMAKE_BINARY_DIR}/pose_two_missing_unplaced.pcd -DOUT=${CMAKE_BINARY_DIR}/pose_two_missing_unplaced.ply
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pose_two_missing.cmake)
  # 180 s, x 5 under the sanitizers as autopose_add_test does (the unplaced test poses twice).
  set(_two_missing_timeout 180)
  if(AUTOPOSE_SANITIZE)
    math(EXPR _two_missing_timeout "${_two_missing_timeout} * 5")
  endif()
  set_tests_properties(test_pose_two_missing_posed test_pose_two_missing_unplaced PROPERTIES TIMEOUT ${_two_missing_timeout})
endif()
# -- posing: the optional denoised data of the two-limb search (scan_denoise.h) --
autopose_add_test(test_scan_denoise SOURCES test_scan_denoise.cpp DEPS autopose_registration TIMEOUT 60)
# -- posing: autopose_pose and autopose_benchmark_pose write the same posed template for the same case --
if(TARGET autopose_pose AND TARGET autopose_benchmark_pose)
  autopose_add_data_test(test_pose_tool_benchmark_identical FILES ama_bouncing/source.obj ama_bouncing/target_mesh.obj
    TIMEOUT 300 COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:autopose_pose> -DBENCHMARK=$<TARGET_FILE:autopose_benchmark_pose>
    -DDATA=${AUTOPOSE_DATA_DIR} -DDIR=${CMAKE_BINARY_DIR}/pose_tool_benchmark_identical
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pose_benchmark_identity.cmake)
endif()
# -- posing: poseTemplate (the pipeline: result, scorer, acceptance rules; poses five times) --
autopose_add_test(test_posing_pipeline SOURCES test_posing_pipeline.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 240)
# -- posing: stiff bones, soft joints (limb_joints.h; one arms-up pose) --
autopose_add_test(test_limb_joints SOURCES test_limb_joints.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 600)
# -- verification (pose_verification.h) --
autopose_add_test(test_pose_verification SOURCES test_pose_verification.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common pcl_io TIMEOUT 300)
# -- the race between the primary readings (HypothesisRace, hypothesis_posing.h) --
autopose_add_test(test_hypothesis_race SOURCES test_hypothesis_race.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 300)
# -- the front/back check (limb_hinges.h): ground truth, and a turned reading kept on a noisy scan --
autopose_add_test(test_front_back SOURCES test_front_back.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 300)
# -- tracking: poseTemplate warm-started from the previous frame (PoseOptions::warm_start) --
autopose_add_test(test_warm_start_sequence SOURCES test_warm_start_sequence.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 300)
