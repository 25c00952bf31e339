# Tests of autopose_surface.
autopose_add_test(test_mesh_sampling SOURCES test_mesh_sampling.cpp DEPS autopose_surface)
autopose_add_test(test_tetrahedralize SOURCES test_tetrahedralize.cpp DEPS autopose_surface TIMEOUT 60)
autopose_add_test(test_mean_value_coordinates SOURCES test_mean_value_coordinates.cpp DEPS autopose_surface TIMEOUT 60)
autopose_add_test(test_control_mesh SOURCES test_control_mesh.cpp DEPS autopose_surface TIMEOUT 120)
autopose_add_test(test_control_mesh_near_contact SOURCES test_control_mesh_near_contact.cpp
  DEPS autopose_surface autopose_simulation TIMEOUT 120)
autopose_add_test(test_mesh_refinement SOURCES test_mesh_refinement.cpp DEPS autopose_surface)
autopose_add_test(test_template_bundle SOURCES test_template_bundle.cpp DEPS autopose_surface TIMEOUT 120)
# the cache under concurrent processes (two builders at once, a reader beside a writer)
autopose_add_test(test_template_bundle_concurrent SOURCES test_template_bundle_concurrent.cpp DEPS autopose_surface TIMEOUT 120)
autopose_add_test(test_template_bundle_observer SOURCES test_template_bundle_observer.cpp DEPS autopose_surface TIMEOUT 60)
if(TARGET autopose_control_mesh)
  autopose_add_test(test_control_mesh_tool SOURCES test_control_mesh_tool.cpp
    DEPS autopose_surface VTK::IOImage VTK::IOLegacy VTK::CommonDataModel CUSTOM_MAIN
    ARGS $<TARGET_FILE:autopose_control_mesh> TIMEOUT 120)
endif()
