// The one source of ogpoe_test_pch (tests/CMakeLists.txt): the target exists to compile the tests'
// shared precompiled header; this file gives it something to build.
