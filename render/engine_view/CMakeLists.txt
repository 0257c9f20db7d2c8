# spreadlab_render_engine: the engine's state as the renderer's SceneView (snapshots, live
# sessions), the headless render driver (frames, movies, jam clips) and patch-map images.
add_library(spreadlab_render_engine STATIC snapshot_view.cpp jam_clips.cpp patch_images.cpp render_driver.cpp
  synthetic_snapshot.cpp)
target_include_directories(spreadlab_render_engine PUBLIC ${SPREADLAB_ROOT})
target_link_libraries(spreadlab_render_engine PUBLIC spreadlab_render spreadlab_record spreadlab_analysis)

# Benchmark (a timing loop, not a test): bench_render_engine [--spheres 50000] [--frames 20]
add_executable(bench_render_engine bench_render_engine.cpp)
target_link_libraries(bench_render_engine PRIVATE spreadlab_render_engine)
