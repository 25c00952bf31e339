# Tests of autopose_common.
