# Tests of autopose_common.
autopose_add_test(test_mesh_validation SOURCES test_mesh_validation.cpp DEPS autopose_common TIMEOUT 60)
autopose_add_test(test_units SOURCES test_units.cpp DEPS autopose_common TIMEOUT 60)
autopose_add_test(test_mesh_io SOURCES test_mesh_io.cpp DEPS autopose_common assimp::assimp TIMEOUT 60)
autopose_add_test(test_cloud_io SOURCES test_cloud_io.cpp DEPS autopose_common pcl_io TIMEOUT 60)
autopose_add_test(test_shared_data SOURCES test_shared_data.cpp DEPS autopose_common TIMEOUT 120)
