# SARCOS benchmark tests: the CI-sized regression on the first 3,000 rows of real SARCOS (skipped
# with a reason when the data are missing) and the MATLAB v5 -> CSV converter.
set(OGPOE_SARCOS_DATA_DIR "$ENV{OGPOE_DATA_DIR}" CACHE PATH
    "folder holding sarcos_real/ (default: OGPOE_DATA_DIR at run time, else /work/shared/data)")
ogpoe_add_gtest_dir(sarcos LIBS ogpoe_sarcos_core)
# Measured (docs/results/sarcos.md): K 43, held-out nMSE 0.0936, prequential nMSE 0.1255.
target_compile_definitions(ogpoe_sarcos_test_sarcos_regression PRIVATE
  OGPOE_SARCOS_DATA_DIR="${OGPOE_SARCOS_DATA_DIR}"
  OGPOE_SARCOS_K_MIN=35 OGPOE_SARCOS_K_MAX=52
  OGPOE_SARCOS_NMSE_HELD_BOUND=0.105 OGPOE_SARCOS_PREQ_NMSE_BOUND=0.14)
target_compile_definitions(ogpoe_sarcos_test_mat_to_csv PRIVATE
  OGPOE_MAT_TO_CSV="${PROJECT_SOURCE_DIR}/sim/sarcos/mat_to_csv.py")
