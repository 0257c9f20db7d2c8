# spreadlab_batch: where many simulations run (scheduler.h): child processes on this machine
# or a Slurm job array. Shared by `sweep` and the gap diagnosis; depends only on util.
add_library(spreadlab_batch STATIC local.cpp slurm.cpp)
target_include_directories(spreadlab_batch PUBLIC ${SPREADLAB_ROOT})
target_link_libraries(spreadlab_batch PUBLIC spreadlab_util nlohmann_json::nlohmann_json)
