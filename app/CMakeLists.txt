# The spreadlab executable. Every app/cmd_*.cpp is one subcommand that registers itself
# (see commands.h); adding a command = adding a file.
file(GLOB SPREADLAB_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
if(NOT TARGET spreadlab_render_engine)  # SPREADLAB_RENDER=OFF: no headless renderer
  list(FILTER SPREADLAB_COMMAND_SOURCES EXCLUDE REGEX "cmd_render\\.cpp$")
endif()
add_executable(spreadlab main.cpp commands.cpp ${SPREADLAB_COMMAND_SOURCES})
target_include_directories(spreadlab PRIVATE ${SPREADLAB_ROOT})
target_link_libraries(spreadlab PRIVATE CLI11::CLI11 spreadlab_util)
# Libraries that exist are linked; each folder adds its own library target.
foreach(lib spreadlab_batch spreadlab_analysis spreadlab_core spreadlab_scene spreadlab_record spreadlab_render spreadlab_render_engine spreadlab_gap)
  if(TARGET ${lib})
    target_link_libraries(spreadlab PRIVATE ${lib})
  endif()
endforeach()

# The window of `spreadlab view`: app/ui_*.cpp as the library spreadlab_ui (the executable and
# tests/app_view link it). Needs the engine's scene views, GLFW and Dear ImGui (libimgui-dev).
pkg_check_modules(IMGUI IMPORTED_TARGET imgui)
pkg_check_modules(UI_GLFW3 IMPORTED_TARGET glfw3)
if(TARGET spreadlab_render_engine AND IMGUI_FOUND AND UI_GLFW3_FOUND)
  file(GLOB SPREADLAB_UI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ui_*.cpp)
  add_library(spreadlab_ui STATIC ${SPREADLAB_UI_SOURCES})
  target_include_directories(spreadlab_ui PUBLIC ${SPREADLAB_ROOT})
  target_compile_definitions(spreadlab_ui PRIVATE SPREADLAB_SOURCE_ROOT="${SPREADLAB_ROOT}")
  target_link_libraries(spreadlab_ui PUBLIC spreadlab_render_engine OpenMP::OpenMP_CXX
                        PRIVATE PkgConfig::IMGUI PkgConfig::UI_GLFW3 ${CMAKE_DL_LIBS})
  target_link_libraries(spreadlab PRIVATE spreadlab_ui)
  target_compile_definitions(spreadlab PRIVATE SPREADLAB_HAVE_VIEW=1)
endif()
