# Short versions of the CTR experiments (sim/experiments, docs/results/ctr.md) through the runtime
# and with the models called directly, with error bounds from measured values plus margin; the
# experiments' Learner (CtrLearner).
ogpoe_add_gtest_dir(experiments LIBS ogpoe_ctr_experiments)
