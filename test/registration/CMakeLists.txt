# Tests of autopose_registration.
