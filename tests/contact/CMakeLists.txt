# Tests of engine/contact/: one GoogleTest executable, one file per kernel it checks.
file(GLOB TEST_CONTACT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_contact main.cpp ${TEST_CONTACT_SOURCES})
target_link_libraries(test_contact PRIVATE spreadlab_core GTest::gtest)
gtest_discover_tests(test_contact DISCOVERY_TIMEOUT 60)
