file(GLOB TEST_RECORD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_record ${TEST_RECORD_SOURCES})
target_link_libraries(test_record PRIVATE spreadlab_record spreadlab_analysis GTest::gtest_main)  # analysis: reads back what the recorders wrote
# whole spreading runs: too slow under ASan, so labelled "slow" (run in the normal build)
gtest_discover_tests(test_record DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS slow)
