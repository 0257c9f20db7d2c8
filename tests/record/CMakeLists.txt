file(GLOB TEST_RECORD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_record ${TEST_RECORD_SOURCES})
target_link_libraries(test_record PRIVATE spreadlab_record GTest::gtest_main)
gtest_discover_tests(test_record DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
