# test_view: the `spreadlab view` window (spreadlab_ui) on the tiny CI scene, under Xvfb. The
# test starts its own Xvfb (-displayfd picks a free display) when DISPLAY is unset, so plain
# `ctest` works on a machine without a display.
add_executable(test_view test_view.cpp)
target_link_libraries(test_view PRIVATE spreadlab_ui GTest::gtest GTest::gtest_main)
target_compile_definitions(test_view PRIVATE SPREADLAB_SOURCE_DIR="${SPREADLAB_ROOT}"
                           SPREADLAB_TEST_BED_CACHE="${CMAKE_CURRENT_BINARY_DIR}/bed_cache")
gtest_discover_tests(test_view PROPERTIES ENVIRONMENT "DISPLAY=" TIMEOUT 300 DISCOVERY_TIMEOUT 60)
