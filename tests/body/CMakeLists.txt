# Tests of engine/body/: one GoogleTest executable, one file per kernel it checks.
file(GLOB TEST_BODY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_body ${TEST_BODY_SOURCES})
target_link_libraries(test_body PRIVATE spreadlab_core GTest::gtest_main)
gtest_discover_tests(test_body DISCOVERY_TIMEOUT 60)
