# The simulation: model, state, neighbours, walls, forces, integration, world, hash. No GL,
# no file formats.
add_library(spreadlab_core STATIC
  clump_template.cpp loop_split.cpp model.cpp neighbours.cpp spatial_order.cpp wall_slots.cpp pair_slots.cpp forces.cpp integrate.cpp world.cpp hash.cpp state_io.cpp)
target_include_directories(spreadlab_core PUBLIC ${SPREADLAB_ROOT})
target_link_libraries(spreadlab_core PUBLIC spreadlab_contact spreadlab_body spreadlab_util Eigen3::Eigen OpenMP::OpenMP_CXX)
