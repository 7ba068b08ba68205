# Concentric-tube robot simulation: closed-form cases, Jacobians, convergence, loads and contact,
# true-robot error band, EM sensor, trajectories, allocation freedom.
ogpoe_add_gtest_dir(ctr LIBS ogpoe::ctr)
