# Short versions of the CTR experiments (sim/experiments, docs/results/ctr.md) with error bounds
# from measured values plus margin.
ogpoe_add_gtest_dir(experiments LIBS ogpoe_ctr_experiments)
