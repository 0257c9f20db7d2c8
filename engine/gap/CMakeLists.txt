# spreadlab_gap: the sim-to-real diagnosis (gap-diagnosis.md): the effects registry, the
# observations format, the statistics (z, chi^2, strength fit, BIC, confounding), the diagnosis
# and the blind self-test. Simulations go through the Simulator interface (simulator.h), so the
# tests inject analytic responses; the CLI's simulator runs `spreadlab run` + `analyze`.
file(GLOB GAP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(spreadlab_gap STATIC ${GAP_SOURCES})
target_include_directories(spreadlab_gap PUBLIC ${SPREADLAB_ROOT})
target_link_libraries(spreadlab_gap PUBLIC spreadlab_batch spreadlab_analysis spreadlab_scene spreadlab_util nlohmann_json::nlohmann_json)
