# Tests of engine/core/: one GoogleTest executable, one file per source file it checks.
file(GLOB TEST_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_core main.cpp ${TEST_CORE_SOURCES})
target_link_libraries(test_core PRIVATE spreadlab_core GTest::gtest)
gtest_discover_tests(test_core DISCOVERY_TIMEOUT 60)
