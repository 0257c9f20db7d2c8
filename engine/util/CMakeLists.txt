pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
add_library(spreadlab_util STATIC atomic_file.cpp png.cpp)
target_include_directories(spreadlab_util PUBLIC ${SPREADLAB_ROOT})
# libstb (Debian) carries the stb_image / stb_image_write implementations: nobody defines
# STB_*_IMPLEMENTATION; include <stb/stb_image_write.h> and link spreadlab_util.
target_link_libraries(spreadlab_util PUBLIC PkgConfig::STB)
