# Helpers that give every library, tool and test the same shape.

# autopose_add_library(<module> SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
# Creates target autopose_<module>, alias autopose::<module>, headers from <module>/include.
function(autopose_add_library module)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target autopose_${module})
  add_library(${target} ${ARG_SOURCES})
  add_library(autopose::${module} ALIAS ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS} $<BUILD_INTERFACE:autopose_build_flags>)
  if(AUTOPOSE_SANITIZE)
    # An installed sanitizer build carries its ABI to the user (the build tree has it globally, see
    # AutoposeCompilerSettings.cmake): Eigen objects that cross the library boundary must be
    # allocated and freed the same way, and the libraries need the ASan/UBSan runtime first.
    target_compile_definitions(${target} INTERFACE $<INSTALL_INTERFACE:EIGEN_MALLOC_ALREADY_ALIGNED=1>)
    target_link_options(${target} INTERFACE $<INSTALL_INTERFACE:-fsanitize=address,undefined>)
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${module})
  set_property(GLOBAL APPEND PROPERTY AUTOPOSE_EXPORTED_TARGETS ${target})
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/include/autopose")
    install(DIRECTORY include/autopose DESTINATION include)
  endif()
endfunction()

# autopose_add_tool(<name> SOURCES ... DEPS ...): binary autopose_<name>.
function(autopose_add_tool name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(autopose_${name} ${ARG_SOURCES} ${AUTOPOSE_SANITIZER_SOURCES})
  target_link_libraries(autopose_${name} PRIVATE ${ARG_DEPS} autopose_build_flags)
  install(TARGETS autopose_${name} RUNTIME DESTINATION bin)
endfunction()

# autopose_add_test(<name> SOURCES ... DEPS ... [CUSTOM_MAIN] [ARGS ...] [LABELS ...] [TIMEOUT s])
# One GoogleTest executable, registered with ctest as one test (data paths go in ARGS).
# CUSTOM_MAIN: the sources define main() (e.g. to read data paths from argv).
function(autopose_add_test name)
  cmake_parse_arguments(ARG "CUSTOM_MAIN" "TIMEOUT" "SOURCES;DEPS;ARGS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} ${AUTOPOSE_SANITIZER_SOURCES})
  if(ARG_CUSTOM_MAIN)
    set(_gtest autopose_test_support)  # main() returns autopose::test::suiteExitCode (RUN_ALL_TESTS ())
  else()
    set(_gtest autopose_gtest_main)    # gtest_main with the skip exit code (test/common/shared_data.h)
  endif()
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} ${_gtest} autopose_build_flags)
  # AUTOPOSE_DATA_DIR comes from autopose_test_support (test/common/shared_data_dir.h).
  target_compile_definitions(${name} PRIVATE AUTOPOSE_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name} ${ARG_ARGS})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  if(AUTOPOSE_SANITIZE)
    # ASan + UBSan slow our Eigen numerics down ~14x (test_gradient_flow: 9.8 s Release, 134 s
    # sanitized); the timeouts are set for Release.
    math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * 5")
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} SKIP_RETURN_CODE 77)
  if(ARG_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()
