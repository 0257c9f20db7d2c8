add_library(spreadlab_util STATIC atomic_file.cpp)
target_include_directories(spreadlab_util PUBLIC ${SPREADLAB_ROOT})
