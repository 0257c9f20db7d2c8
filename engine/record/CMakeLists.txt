# Observers of a run (flow, wake, profiles, layer), snapshots, and the run driver.
file(GLOB RECORD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(spreadlab_record STATIC ${RECORD_SOURCES})
target_include_directories(spreadlab_record PUBLIC ${SPREADLAB_ROOT})
target_link_libraries(spreadlab_record PUBLIC spreadlab_scene spreadlab_core nlohmann_json::nlohmann_json)
