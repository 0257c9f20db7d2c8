# Body forces (fields acting on whole clumps: air drag) and their registry (body_forces.def).
add_library(spreadlab_body STATIC registry.cpp air_drag.cpp)
target_include_directories(spreadlab_body PUBLIC ${SPREADLAB_ROOT})
target_link_libraries(spreadlab_body PUBLIC spreadlab_util)
