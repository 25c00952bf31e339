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
  # The same verdicts without the shared data, on meshes written here: two separate tetrahedra
  # (2 pieces) and a square ring of 4 x 4 quads (16 vertices, 48 edges, 32 triangles: genus 1).
  set(_pieces "")
  foreach(_offset 0 3)
    math(EXPR _far "${_offset} + 1")
    string(APPEND _pieces "v ${_offset} 0 0\nv ${_far} 0 0\nv ${_offset} 1 0\nv ${_offset} 0 1\n")
  endforeach()
  string(APPEND _pieces "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\nf 5 7 6\nf 5 6 8\nf 5 8 7\nf 6 7 8\n")
  file(WRITE ${_out}/two_pieces.obj "${_pieces}")
  set(_ring "")
  foreach(_corner "1 1" "-1 1" "-1 -1" "1 -1")
    separate_arguments(_c UNIX_COMMAND "${_corner}")
    list(GET _c 0 _sx)
    list(GET _c 1 _sz)
    foreach(_section "4 -1" "4 1" "2 1" "2 -1")
      separate_arguments(_s UNIX_COMMAND "${_section}")
      list(GET _s 0 _radius)
      list(GET _s 1 _y)
      math(EXPR _x "${_sx} * ${_radius}")
      math(EXPR _z "${_sz} * ${_radius}")
      string(APPEND _ring "v ${_x} ${_y} ${_z}\n")
    endforeach()
  endforeach()
  foreach(_u RANGE 3)
    foreach(_v RANGE 3)
      math(EXPR _a "${_u} * 4 + ${_v} + 1")
      math(EXPR _b "((${_u} + 1) % 4) * 4 + ${_v} + 1")
      math(EXPR _c "((${_u} + 1) % 4) * 4 + (${_v} + 1) % 4 + 1")
      math(EXPR _d "${_u} * 4 + (${_v} + 1) % 4 + 1")
      string(APPEND _ring "f ${_a} ${_b} ${_c}\nf ${_a} ${_c} ${_d}\n")
    endforeach()
  endforeach()
  file(WRITE ${_out}/genus_one_ring.obj "${_ring}")
  autopose_tool_test(tool_template_rejects_generated_pieces fail "two_pieces.obj.*2 connected components"
    $<TARGET_FILE:autopose_template> -i ${_out}/two_pieces.obj ${_out}/rejected_generated.ply)
  autopose_tool_test(tool_template_generated_genus_warning 0 "genus 1"
    $<TARGET_FILE:autopose_template> -i ${_out}/genus_one_ring.obj ${_out}/genus1_generated.ply)
  autopose_tool_test(tool_template_missing_input fail "no such file"
    $<TARGET_FILE:autopose_template> -i ${_out}/does_not_exist.obj ${_out}/x.ply)
endif()
