# SARCOS benchmark tests: the CI-sized regression on the first 3,000 rows of real SARCOS (skipped
# with a reason when the data are missing) and the MATLAB v5 -> CSV converter.
set(OGPOE_SARCOS_DATA_DIR "$ENV{OGPOE_DATA_DIR}" CACHE PATH
    "folder holding sarcos_real/ (default: OGPOE_DATA_DIR at run time, else /work/shared/data)")
ogpoe_add_gtest_dir(sarcos LIBS ogpoe_sarcos_core)
# Measured on the first 3,000 rows, scored on the first 1,200 test rows (docs/results/sarcos.md,
# 2026-12-15): paper K 43, held-out nMSE 0.00403, prequential 0.1216; shared K 240, held-out nMSE
# 0.00049, prequential 0.1641. Bounds: K within a few experts, nMSE with a margin of ~25 % (paper)
# and ~60 % (shared: the value is small, so compiler/architecture differences weigh more).
target_compile_definitions(ogpoe_sarcos_test_sarcos_regression PRIVATE
  OGPOE_SARCOS_DATA_DIR="${OGPOE_SARCOS_DATA_DIR}"
  OGPOE_SARCOS_PAPER_K_MIN=38 OGPOE_SARCOS_PAPER_K_MAX=48
  OGPOE_SARCOS_PAPER_NMSE_HELD_BOUND=0.0050 OGPOE_SARCOS_PAPER_PREQ_NMSE_BOUND=0.14
  OGPOE_SARCOS_SHARED_K_MIN=220 OGPOE_SARCOS_SHARED_K_MAX=260
  OGPOE_SARCOS_SHARED_NMSE_HELD_BOUND=0.0008 OGPOE_SARCOS_SHARED_PREQ_NMSE_BOUND=0.19)
target_compile_definitions(ogpoe_sarcos_test_mat_to_csv PRIVATE
  OGPOE_MAT_TO_CSV="${PROJECT_SOURCE_DIR}/sim/sarcos/mat_to_csv.py")
# Issue 14's robust configuration (docs/results/robots.md): the first 3,000 real-SARCOS rows and
# a simulated Panda stream, each against linear least squares. Measured 2026-12-18 (this machine):
# SARCOS K 335, held-out nMSE 0.00028, prequential 0.2175; Panda K 153, held-out nMSE 0.195.
# Bounds: ~60 % margin on the small SARCOS value, ~20 % on the others. The default configuration
# (OgpoeConfig's defaults), measured 2026-12-21: SARCOS K 351, held-out 0.00050, prequential
# 0.344 (lambda 1: 0.00117, lambda 8: 0.0220; linear 0.0515); Panda K 153, held-out 0.221
# (lambda 1: 0.263, lambda 8: 0.208; linear 0.413). The same margins. With the global expert
# (measured 2026-12-24): SARCOS held-out 0.00043, prequential 0.254 (lambda 1: 0.00053, lambda 8:
# 0.00869); Panda held-out 0.303 (lambda 1: 0.330, lambda 8: 0.201): this seed-11 stream is the
# one short arm stream measured where the global expert costs tau 1 (+37 %; seeds 12-14: -2 to
# -5 % on tau 1, -50 to -84 % on tau 4; docs/results/robots.md). The same margins.
if(TARGET ogpoe_arm)
  target_link_libraries(ogpoe_sarcos_test_robust_regression PRIVATE ogpoe::arm)
  target_compile_definitions(ogpoe_sarcos_test_robust_regression PRIVATE
    OGPOE_SARCOS_DATA_DIR="${OGPOE_SARCOS_DATA_DIR}"
    OGPOE_ROBUST_SARCOS_NMSE_HELD_BOUND=0.00045 OGPOE_ROBUST_SARCOS_PREQ_NMSE_BOUND=0.27
    OGPOE_ROBUST_PANDA_NMSE_HELD_BOUND=0.235
    OGPOE_DEFAULT_SARCOS_NMSE_HELD_BOUND=0.0007 OGPOE_DEFAULT_SARCOS_PREQ_NMSE_BOUND=0.31
    OGPOE_DEFAULT_PANDA_NMSE_HELD_BOUND=0.36)
else()
  set_target_properties(ogpoe_sarcos_test_robust_regression PROPERTIES EXCLUDE_FROM_ALL TRUE)
endif()
