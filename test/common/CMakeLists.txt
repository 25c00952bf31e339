# Tests of autopose_common.
autopose_add_test(test_mesh_validation SOURCES test_mesh_validation.cpp DEPS autopose_common TIMEOUT 60)
autopose_add_test(test_units SOURCES test_units.cpp DEPS autopose_common TIMEOUT 60)
autopose_add_test(test_command_line SOURCES test_command_line.cpp DEPS autopose_common TIMEOUT 60)
autopose_add_test(test_mesh_io SOURCES test_mesh_io.cpp DEPS autopose_common assimp::assimp TIMEOUT 60)
if(AUTOPOSE_SANITIZE)
  # Third-party leaks on the error paths of cut files (see lsan.supp); ours are still reported.
  set_tests_properties(test_mesh_io PROPERTIES
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")
endif()
autopose_add_test(test_cloud_io SOURCES test_cloud_io.cpp DEPS autopose_common pcl_io TIMEOUT 60)
autopose_add_test(test_progress SOURCES test_progress.cpp DEPS autopose_common TIMEOUT 60)
autopose_add_test(test_shared_data SOURCES test_shared_data.cpp DEPS autopose_common TIMEOUT 120)

# Smoke runs of autopose_template (exit code and the report's key lines).
if(TARGET autopose_template)
  function(autopose_tool_test name expect_exit regex)
    string(REPLACE ";" "\\;" _regex "${regex}")
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${ARGN}" -DEXPECT_EXIT=${expect_exit}
      "-DEXPECT_REGEX=${_regex}" -P ${CMAKE_CURRENT_SOURCE_DIR}/run_tool.cmake)
    set_tests_properties(${name} PROPERTIES TIMEOUT 60)
  endfunction()
  # The same for a run that reads <data_file> of the shared data folder: skipped when it is missing.
  function(autopose_tool_data_test name expect_exit regex data_file)
    string(REPLACE ";" "\\;" _regex "${regex}")
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${ARGN}" -DEXPECT_EXIT=${expect_exit}
      "-DEXPECT_REGEX=${_regex}" -DDATA_DIR=${AUTOPOSE_DATA_DIR} -DDATA_FILES=${data_file}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_tool.cmake)
    set_tests_properties(${name} PROPERTIES TIMEOUT 60 SKIP_REGULAR_EXPRESSION "${AUTOPOSE_DATA_SKIP_REGEX}")
  endfunction()
  set(_out ${CMAKE_BINARY_DIR}/test_scratch/tool_template)
  file(MAKE_DIRECTORY ${_out})
  # The issue and the data README: 13,380 welded vertices, watertight, genus 0, 1.66 m tall.
  autopose_tool_test(tool_template_default 0 "vertices: +13380.*watertight: +yes.*genus: +0.*height: +16[56][0-9]\\.[0-9] mm"
    $<TARGET_FILE:autopose_template> ${_out}/template.ply)
  autopose_tool_test(tool_template_help 0 "Syntax is:" $<TARGET_FILE:autopose_template> -h)
  autopose_tool_test(tool_template_no_output fail "Syntax is:" $<TARGET_FILE:autopose_template>)
  # README: bodies_apose/20.obj is in four pieces; 09.obj is watertight of genus 1.
  autopose_tool_data_test(tool_template_rejects_pieces fail "20.obj.*4 connected components" bodies_apose/20.obj
    $<TARGET_FILE:autopose_template> -i ${AUTOPOSE_DATA_DIR}/bodies_apose/20.obj ${_out}/rejected.ply)
  autopose_tool_data_test(tool_template_genus_warning 0 "genus 1" bodies_apose/09.obj
    $<TARGET_FILE:autopose_template> -i ${AUTOPOSE_DATA_DIR}/bodies_apose/09.obj ${_out}/genus1.ply)
  autopose_tool_test(tool_template_missing_input fail "no such file"
    $<TARGET_FILE:autopose_template> -i ${_out}/does_not_exist.obj ${_out}/x.ply)
endif()
