# Tests of autopose_surface.
autopose_add_test(test_mesh_sampling SOURCES test_mesh_sampling.cpp DEPS autopose_surface)
