# ogpoe-stream end to end: the stable command line, the JSON line and the error messages.
if(TARGET ogpoe-stream)
  ogpoe_add_gtest(ogpoe_stream_test_cli SOURCES test_stream_cli.cpp LABELS stream LIBS ogpoe_toy)
  target_compile_definitions(ogpoe_stream_test_cli PRIVATE
    OGPOE_STREAM_EXE="$<TARGET_FILE:ogpoe-stream>")
  add_dependencies(ogpoe_stream_test_cli ogpoe-stream)
endif()
