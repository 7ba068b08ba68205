# Runtime tests (label `runtime`): one GoogleTest program per test_*.cpp.
ogpoe_add_gtest_dir(runtime LIBS ogpoe::runtime)
