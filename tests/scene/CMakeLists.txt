file(GLOB TEST_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_scene ${TEST_SCENE_SOURCES})
target_link_libraries(test_scene PRIVATE spreadlab_scene GTest::gtest_main)
gtest_discover_tests(test_scene DISCOVERY_TIMEOUT 60)
