# Tests of autopose_features.
autopose_add_test(test_spectral_embedding SOURCES test_spectral_embedding.cpp DEPS autopose_features TIMEOUT 120)
