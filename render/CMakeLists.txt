# spreadlab_render: the OpenGL renderer shared by the window (GLFW) and the headless path (EGL).
# It draws a SceneView (scene_view.h) and does not depend on the engine.
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(GLFW3 IMPORTED_TARGET glfw3)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(Threads REQUIRED)

# Shaders (shaders/*.glsl) are embedded as raw strings at build time, so the executables run
# from anywhere.
file(GLOB SPREADLAB_SHADER_FILES CONFIGURE_DEPENDS ${SPREADLAB_ROOT}/shaders/*.glsl)
set(SPREADLAB_EMBEDDED_SHADERS ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${SPREADLAB_EMBEDDED_SHADERS}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SPREADLAB_EMBEDDED_SHADERS} "-DSHADERS=${SPREADLAB_SHADER_FILES}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${SPREADLAB_SHADER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding GLSL shaders"
  VERBATIM)

add_library(spreadlab_render STATIC
  gl_context.cpp egl_context.cpp camera.cpp colour_map.cpp renderer.cpp text.cpp
  headless.cpp image_io.cpp ffmpeg_pipe.cpp synthetic_scene.cpp shaders.cpp render_scale.cpp frame_compositor.cpp
  ${SPREADLAB_EMBEDDED_SHADERS})
target_include_directories(spreadlab_render PUBLIC ${SPREADLAB_ROOT})
target_link_libraries(spreadlab_render PUBLIC PkgConfig::EPOXY PkgConfig::EGL
                      PRIVATE PkgConfig::STB Threads::Threads)
if(GLFW3_FOUND)
  target_sources(spreadlab_render PRIVATE window_context.cpp)
  target_link_libraries(spreadlab_render PUBLIC PkgConfig::GLFW3)
  target_compile_definitions(spreadlab_render PUBLIC SPREADLAB_HAVE_GLFW=1)
endif()

# Benchmark (a plain timing loop, not a test): bench_render [--sizes 10000,50000,100000] ...
add_executable(bench_render bench/bench_render.cpp)
target_link_libraries(bench_render PRIVATE spreadlab_render)
add_subdirectory(engine_view)
