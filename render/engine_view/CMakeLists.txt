# spreadlab_render_engine: the engine's state as the renderer's SceneView (snapshots, live
# sessions), the headless render driver (frames, movies, jam clips) and patch-map images.
add_library(spreadlab_render_engine STATIC snapshot_view.cpp)
target_include_directories(spreadlab_render_engine PUBLIC ${SPREADLAB_ROOT})
target_link_libraries(spreadlab_render_engine PUBLIC spreadlab_render spreadlab_record spreadlab_analysis)
