# The simulation: model, state, neighbours, walls, forces, integration, world, hash. No GL,
# no file formats.
add_library(spreadlab_core STATIC
  clump_template.cpp close_list.cpp loop_split.cpp model.cpp neighbours.cpp spatial_order.cpp wall_slots.cpp pair_slots.cpp forces.cpp integrate.cpp plain_spheres_lanes.cpp moves_lanes.cpp skin_tuner.cpp world.cpp hash.cpp state_io.cpp)
target_include_directories(spreadlab_core PUBLIC ${SPREADLAB_ROOT})
target_link_libraries(spreadlab_core PUBLIC spreadlab_contact spreadlab_body spreadlab_util Eigen3::Eigen OpenMP::OpenMP_CXX)
# The force stage's loops (the pair rows, the gather) on 32-byte boundaries: their speed moved by
# 2-5 % with where the linker happened to place them (session 23: dropping an unused branch made
# the spreading case 4 % slower on one thread; with the alignment it was as fast as before).
# Speed only: the instructions are the same.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(forces.cpp PROPERTIES COMPILE_OPTIONS "-falign-loops=32")
endif()
