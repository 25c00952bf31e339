# Tests of autopose_features.
