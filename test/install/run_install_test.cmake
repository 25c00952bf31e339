# ctest driver: installs the build tree into a folder of the build dir, then configures, builds
# and runs test/install/downstream against it with find_package(autopose).
# Variables: BUILD_DIR, PREFIX, DOWNSTREAM_SOURCE, DOWNSTREAM_BUILD, GENERATOR, CXX_FLAGS, CONFIG.
foreach(_v BUILD_DIR PREFIX DOWNSTREAM_SOURCE DOWNSTREAM_BUILD GENERATOR)
  if(NOT DEFINED ${_v})
    message(FATAL_ERROR "run_install_test.cmake: ${_v} not set")
  endif()
endforeach()

function(run step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install test: ${step} failed (exit ${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "install test: ${step}: ok")
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${PREFIX}" "${DOWNSTREAM_BUILD}")
run("cmake --install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${PREFIX}" --config "${CONFIG}")
foreach(_f include/autopose/common/mesh_io.h bin/autopose_template)
  if(NOT EXISTS "${PREFIX}/${_f}")
    message(FATAL_ERROR "install test: ${PREFIX}/${_f} was not installed")
  endif()
endforeach()
file(GLOB_RECURSE _configs "${PREFIX}/*/autoposeConfig.cmake")
if(NOT _configs)
  message(FATAL_ERROR "install test: no autoposeConfig.cmake under ${PREFIX}")
endif()
run("configure downstream" ${CMAKE_COMMAND} -S "${DOWNSTREAM_SOURCE}" -B "${DOWNSTREAM_BUILD}" -G "${GENERATOR}"
    "-DCMAKE_PREFIX_PATH=${PREFIX}" "-DCMAKE_BUILD_TYPE=${CONFIG}" "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}"
    "-DCMAKE_EXE_LINKER_FLAGS=${CXX_FLAGS}")
run("build downstream" ${CMAKE_COMMAND} --build "${DOWNSTREAM_BUILD}")
run("run downstream" "${DOWNSTREAM_BUILD}/downstream")
message(STATUS "${last_output}")
# The installed tool runs from the install tree (RPATH $ORIGIN/../lib).
run("run installed autopose_template -h" "${PREFIX}/bin/autopose_template" -h)
