# Tests of engine/gap/ (one GoogleTest executable): the physics of each effect through the
# engine kernels and World, the observations format, the statistics on synthetic responses,
# and end-to-end diagnose/selftest with an injected analytic simulator (no real spreading runs).
file(GLOB TEST_GAP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_gap main.cpp ${TEST_GAP_SOURCES})
target_link_libraries(test_gap PRIVATE spreadlab_gap spreadlab_scene spreadlab_core GTest::gtest)
gtest_discover_tests(test_gap DISCOVERY_TIMEOUT 60)
