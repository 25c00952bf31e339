# The public stand-in for the real-data tool tests (test_pose_tool_screenshot, test_pose_example):
# the README's main job through the tools, on the default template and a simulated scan, so that
# a clone without ../shared still poses end to end, renders the screenshot and runs doc/example.
#   autopose_template template.ply
#   autopose_simulate scan.pcd -pose walking -cameras three -sigma 5 -motion random -motion_seed 7 -points 20000 -seed 7
#   autopose_pose scan.pcd out.ply -rigid -truth scan_truth.ply -screenshot out.png
#   pose_example template.ply scan.pcd example.ply
# Checks against the simulator's truth with the benchmark's failure lines (doc/benchmark_pose.md):
# vertex error mean under 30 mm and scan->mesh mean under 10 mm; the PNG is not blank (a blank
# render compresses to a few kB); the example converges (exit 0) and writes its mesh.
# -DTEMPLATE_TOOL -DSIMULATE -DTOOL -DEXAMPLE -DDIR=<scratch folder>
file(REMOVE_RECURSE "${DIR}")
file(MAKE_DIRECTORY "${DIR}")
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (exit ${rc}):\n${out}\n${err}")
  endif()
  set(all "${out}\n${err}" PARENT_SCOPE)
endfunction()
run(autopose_template "${TEMPLATE_TOOL}" "${DIR}/template.ply")
run(autopose_simulate "${SIMULATE}" "${DIR}/scan.pcd" -pose walking -cameras three -sigma 5 -motion random
    -motion_seed 7 -points 20000 -seed 7)
run(autopose_pose "${TOOL}" "${DIR}/scan.pcd" "${DIR}/out.ply" -rigid -truth "${DIR}/scan_truth.ply"
    -screenshot "${DIR}/out.png")
if(NOT all MATCHES "Vertex error against [^\n]*: mean ([0-9.]+) mm")
  message(FATAL_ERROR "no vertex error line in the output:\n${all}")
endif()
set(vertex_mm ${CMAKE_MATCH_1})
if(NOT all MATCHES "Fit \\(scan -> posed template[^\n]*\n *mean ([0-9.]+) mm")
  message(FATAL_ERROR "no fit line in the output:\n${all}")
endif()
set(fit_mm ${CMAKE_MATCH_1})
if(NOT vertex_mm LESS 30 OR NOT fit_mm LESS 10)
  message(FATAL_ERROR "posing failed the benchmark's lines: vertex error mean ${vertex_mm} mm (< 30), "
                      "scan->mesh mean ${fit_mm} mm (< 10):\n${all}")
endif()
if(NOT EXISTS "${DIR}/out.ply" OR NOT EXISTS "${DIR}/out.png")
  message(FATAL_ERROR "autopose_pose wrote no ${DIR}/out.ply or out.png:\n${all}")
endif()
file(SIZE "${DIR}/out.png" size)
if(size LESS 20000)
  message(FATAL_ERROR "${DIR}/out.png is only ${size} bytes: blank render?")
endif()
run(pose_example "${EXAMPLE}" "${DIR}/template.ply" "${DIR}/scan.pcd" "${DIR}/example.ply")
if(NOT EXISTS "${DIR}/example.ply")
  message(FATAL_ERROR "pose_example converged but wrote no ${DIR}/example.ply:\n${all}")
endif()
message("vertex error mean ${vertex_mm} mm, scan->mesh mean ${fit_mm} mm, screenshot ${size} bytes")
