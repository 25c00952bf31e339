# autopose_pose and autopose_benchmark_pose call the same pipeline (poseTemplate), so what the
# benchmark measures is what a user runs: on one case of the benchmark (ama_bouncing's partial mesh),
# the posed template the tool writes and the one the benchmark posed (-write_posed) must be the same
# bytes.
#   TOOL, BENCHMARK: the two executables; DATA: the shared data folder; DIR: a scratch folder.
# Run through autopose_add_data_test (test/CMakeLists.txt), which skips it without the data folder.
if(NOT "$ENV{AUTOPOSE_DATA_DIR}" STREQUAL "")
  set(DATA "$ENV{AUTOPOSE_DATA_DIR}")  # the run-time override of the data folder, as the wrapper reads it
endif()
file(REMOVE_RECURSE "${DIR}")
file(MAKE_DIRECTORY "${DIR}")
execute_process(COMMAND "${TOOL}" "${DATA}/ama_bouncing/source.obj" "${DATA}/ama_bouncing/target_mesh.obj" "${DIR}/tool.ply"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS "${DIR}/tool.ply")
  message(FATAL_ERROR "autopose_pose failed (exit ${rc}):\n${out}\n${err}")
endif()
execute_process(COMMAND "${BENCHMARK}" -data "${DATA}" -only "ama_bouncing partial mesh" -write_posed "${DIR}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(posed "${DIR}/ama_bouncing_partial_mesh.ply")
if(NOT rc EQUAL 0 OR NOT EXISTS "${posed}")
  message(FATAL_ERROR "autopose_benchmark_pose did not pose the case (exit ${rc}, no ${posed}):\n${out}\n${err}")
endif()
execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files "${DIR}/tool.ply" "${posed}" RESULT_VARIABLE differ)
if(NOT differ EQUAL 0)
  message(FATAL_ERROR "the tool's ${DIR}/tool.ply and the benchmark's ${posed} differ")
endif()
