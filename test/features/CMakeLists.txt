# Tests of autopose_features.
autopose_add_test(test_spectral_embedding SOURCES test_spectral_embedding.cpp DEPS autopose_features TIMEOUT 120)
autopose_add_test(test_gps_estimation SOURCES test_gps_estimation.cpp DEPS autopose_features pcl_io TIMEOUT 120)
autopose_add_test(test_gps_real_bodies SOURCES test_gps_real_bodies.cpp DEPS autopose_features TIMEOUT 120)
