# Cross-layer tests: the lib/ model as the runtime's Learner.
if(TARGET ogpoe::runtime)
  ogpoe_add_gtest_dir(integration LIBS ogpoe::runtime ogpoe_toy)
endif()
