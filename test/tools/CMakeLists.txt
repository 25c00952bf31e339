# Tests of the tools' shared batch helpers (tools/batch/) and the batch / scale-out recipes.
autopose_add_test(test_batch_helpers SOURCES test_batch_helpers.cpp DEPS autopose_tool_batch autopose_common TIMEOUT 60)
