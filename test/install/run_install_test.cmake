# ctest driver: installs the build tree into a folder of the build dir, then configures, builds
# and runs test/install/downstream against it with find_package(autopose).
# Variables: BUILD_DIR, PREFIX, DOWNSTREAM_SOURCE, DOWNSTREAM_BUILD, GENERATOR, CONFIG and
# INSTRUMENTED_CXX_FLAGS (sanitizer builds: a second downstream build compiled with these flags).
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
# The plain downstream build gets no flags: everything it needs must come from find_package.
set(_variants plain)
if(INSTRUMENTED_CXX_FLAGS)
  list(APPEND _variants instrumented)
endif()
foreach(_variant ${_variants})
  set(_build "${DOWNSTREAM_BUILD}/${_variant}")
  set(_flags "")
  if(_variant STREQUAL "instrumented")
    set(_flags "${INSTRUMENTED_CXX_FLAGS}")
  endif()
  run("configure downstream (${_variant})" ${CMAKE_COMMAND} -S "${DOWNSTREAM_SOURCE}" -B "${_build}" -G "${GENERATOR}"
      "-DCMAKE_PREFIX_PATH=${PREFIX}" "-DCMAKE_BUILD_TYPE=${CONFIG}" "-DCMAKE_CXX_FLAGS=${_flags}")
  run("build downstream (${_variant})" ${CMAKE_COMMAND} --build "${_build}")
  run("run downstream (${_variant})" "${_build}/downstream")
  message(STATUS "${last_output}")
endforeach()
# The installed tool runs from the install tree (RPATH $ORIGIN/../lib).
run("run installed autopose_template -h" "${PREFIX}/bin/autopose_template" -h)
