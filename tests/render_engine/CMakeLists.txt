# test_render_engine: snapshots -> SceneView, frames of a real tiny run drawn headless (EGL, no
# display) and checked pixel by pixel, movies (ffprobe), jam clips.
if(NOT TARGET spreadlab_render_engine)
  return()
endif()
add_executable(test_render_engine test_render_engine.cpp)
target_link_libraries(test_render_engine PRIVATE spreadlab_render_engine GTest::gtest GTest::gtest_main)
target_compile_definitions(test_render_engine PRIVATE
  SPREADLAB_SOURCE_DIR="${SPREADLAB_ROOT}"
  SPREADLAB_REFERENCE_DIR="${SPREADLAB_ROOT}/assets/reference")
# Each test is its own process (its own EGL context); run with DISPLAY unset.
gtest_discover_tests(test_render_engine PROPERTIES ENVIRONMENT "DISPLAY=" DISCOVERY_TIMEOUT 60)
