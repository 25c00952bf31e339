# Tests of autopose_registration.
# -- posing --
autopose_add_test(test_invertible_fem SOURCES test_invertible_fem.cpp DEPS autopose_registration TIMEOUT 60)
# -- correspondences --
autopose_add_test(test_extrema_correspondence SOURCES test_extrema_correspondence.cpp
  DEPS autopose_registration autopose_common TIMEOUT 120)
# -- posing --
autopose_add_test(test_gradient_flow SOURCES test_gradient_flow.cpp DEPS autopose_registration autopose_common TIMEOUT 120)
