# Installs the build tree into <build>/test_install/prefix and builds a downstream project
# against it with find_package(autopose). Needs the whole tree built (ctest runs after the build).
# A sanitizer build is consumed twice: once plain (the exported targets alone must bring the
# ASan/UBSan runtime), once instrumented like the libraries (the exported targets must bring
# Eigen's allocation ABI, or Eigen objects crossing the boundary are freed the wrong way).
set(_flags "")
if(AUTOPOSE_SANITIZE)
  set(_flags "-fsanitize=address,undefined")
endif()
set(_config "${CMAKE_BUILD_TYPE}")
if(NOT _config)
  set(_config Release)
endif()
add_test(NAME test_install
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR}
    -DPREFIX=${CMAKE_BINARY_DIR}/test_install/prefix
    -DDOWNSTREAM_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/downstream
    -DDOWNSTREAM_BUILD=${CMAKE_BINARY_DIR}/test_install/downstream
    "-DGENERATOR=${CMAKE_GENERATOR}"
    "-DINSTRUMENTED_CXX_FLAGS=${_flags}"
    -DCONFIG=${_config}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_install_test.cmake)
set_tests_properties(test_install PROPERTIES TIMEOUT 300 LABELS install)
