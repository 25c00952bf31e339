# Tests of autopose_simulation.
autopose_add_test(test_scan_simulation SOURCES test_scan_simulation.cpp DEPS autopose_simulation TIMEOUT 60)
autopose_add_test(test_poseable_template SOURCES test_poseable_template.cpp DEPS autopose_simulation TIMEOUT 60)
