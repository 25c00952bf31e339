# Tests of autopose_simulation.
