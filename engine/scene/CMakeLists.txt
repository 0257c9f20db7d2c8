# Scene files -> Model + State: TOML loading and validation, the powder (size distribution,
# shape templates), the poured bed and its cache, the spreading case. Every .cpp here is part
# of the library (one purpose per file).
file(GLOB SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(spreadlab_scene STATIC ${SCENE_SOURCES})
target_include_directories(spreadlab_scene PUBLIC ${SPREADLAB_ROOT})
target_link_libraries(spreadlab_scene PUBLIC spreadlab_core tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
target_compile_definitions(spreadlab_scene PUBLIC SPREADLAB_SOURCE_DIR="${SPREADLAB_ROOT}")
