# ogpoe-ctr-experiments: the paper's CTR experiments (Section V) on the simulated robot (issue 9,
# docs/results/ctr.md), through the runtime (RT loop, worker, HAL over the simulated CiA 402
# drives and NDI tracker) and, as a cross-check, with the models called directly. The experiment
# core is a library so tests/experiments runs short versions.
add_library(ogpoe_ctr_experiments STATIC ctr_experiments.cpp ctr_runtime.cpp)
target_include_directories(ogpoe_ctr_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ogpoe_ctr_experiments PUBLIC ogpoe::ctr ogpoe::lib ogpoe::shapes ogpoe::runtime
                                                   ogpoe::sim_devices_ctr Threads::Threads)
ogpoe_apply_warnings(ogpoe_ctr_experiments)

add_executable(ogpoe-ctr-experiments ctr_experiments_main.cpp)
target_link_libraries(ogpoe-ctr-experiments PRIVATE ogpoe_ctr_experiments)
ogpoe_apply_warnings(ogpoe-ctr-experiments)
