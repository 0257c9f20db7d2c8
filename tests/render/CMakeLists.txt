# test_render: the renderer drawn headless (EGL, no display) and checked pixel by pixel.
add_executable(test_render test_render.cpp)
target_link_libraries(test_render PRIVATE spreadlab_render GTest::gtest GTest::gtest_main)
target_compile_definitions(test_render PRIVATE
  SPREADLAB_REFERENCE_DIR="${SPREADLAB_ROOT}/assets/reference")
# Each test is its own process (its own EGL context); run with DISPLAY unset.
gtest_discover_tests(test_render PROPERTIES ENVIRONMENT "DISPLAY=" DISCOVERY_TIMEOUT 60)

# test_render_scale: the dynamic-resolution controller (render_scale.h), pure logic, no GL.
add_executable(test_render_scale test_render_scale.cpp)
target_link_libraries(test_render_scale PRIVATE spreadlab_render GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_render_scale DISCOVERY_TIMEOUT 60)
