# Contact sub-models (stateless kernels) and their registry (laws.def).
add_library(spreadlab_contact STATIC
  registry.cpp normal_hertz.cpp normal_jkr.cpp damping_viscoelastic.cpp tangential_mindlin.cpp
  rolling_resistance.cpp capillary.cpp)
target_include_directories(spreadlab_contact PUBLIC ${SPREADLAB_ROOT})
target_link_libraries(spreadlab_contact PUBLIC spreadlab_util)
