ogpoe_add_gtest_dir(lib LIBS ogpoe_toy)
# Toy regression bound: measured median of seeds 0-9 is 0.0399 (docs/results/toy.md), plus margin.
target_compile_definitions(ogpoe_lib_test_ogpoe_model PRIVATE OGPOE_TOY_RMSE_BOUND=0.050)

# The no-heap symbol check must pass on lib/ and must reject an archive that uses the heap.
add_library(ogpoe_fixture_uses_heap STATIC fixtures/uses_heap.cpp)
add_test(NAME lib_no_heap_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DARCHIVE=$<TARGET_FILE:ogpoe_lib_objects>
          -P ${PROJECT_SOURCE_DIR}/cmake/check_no_heap.cmake)
add_test(NAME lib_no_heap_check_rejects_heap_user
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DARCHIVE=$<TARGET_FILE:ogpoe_fixture_uses_heap>
          -P ${PROJECT_SOURCE_DIR}/cmake/check_no_heap.cmake)
set_tests_properties(lib_no_heap_symbols lib_no_heap_check_rejects_heap_user PROPERTIES LABELS lib)
set_tests_properties(lib_no_heap_check_rejects_heap_user PROPERTIES
  PASS_REGULAR_EXPRESSION "lib/ must not use the heap or exceptions.*(malloc|operator new)")
