# The spreadlab executable. Every app/cmd_*.cpp is one subcommand that registers itself
# (see commands.h); adding a command = adding a file.
file(GLOB SPREADLAB_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/ui_*.cpp)
add_executable(spreadlab main.cpp commands.cpp ${SPREADLAB_COMMAND_SOURCES})
target_include_directories(spreadlab PRIVATE ${SPREADLAB_ROOT})
target_link_libraries(spreadlab PRIVATE CLI11::CLI11 spreadlab_util)
# Libraries that exist are linked; each folder adds its own library target.
foreach(lib spreadlab_analysis spreadlab_core spreadlab_scene spreadlab_record spreadlab_render spreadlab_render_engine spreadlab_gap)
  if(TARGET ${lib})
    target_link_libraries(spreadlab PRIVATE ${lib})
  endif()
endforeach()
