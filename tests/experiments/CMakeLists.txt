# Short versions of the CTR experiments (sim/experiments, docs/results/ctr.md) through the runtime
# and with the models called directly, with error bounds from measured values plus margin; the
# experiments' Learner (CtrLearner).
ogpoe_add_gtest_dir(experiments LIBS ogpoe_ctr_experiments)
# The threaded real-time mode, short (~10 s wall clock).
ogpoe_add_gtest(ogpoe_experiments_realtime_smoke SOURCES realtime_smoke.cpp
  LIBS ogpoe_ctr_experiments LABELS experiments TIMEOUT 300)
