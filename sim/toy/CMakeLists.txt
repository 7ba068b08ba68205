# The 1-D sinc toy of the OGPoE paper: data generator (header) and the Fig. 2 experiment.
add_library(ogpoe_toy INTERFACE)
add_library(ogpoe::toy ALIAS ogpoe_toy)
target_include_directories(ogpoe_toy INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

add_executable(ogpoe-toy toy_experiment.cpp)
target_link_libraries(ogpoe-toy PRIVATE ogpoe::lib ogpoe::shapes ogpoe_toy)
ogpoe_apply_warnings(ogpoe-toy)
