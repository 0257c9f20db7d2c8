# Tests mirror the source folders: tests/<folder>/ holds the tests of engine/<folder>/ (or
# render/, app/). Each sub-folder adds one GoogleTest executable registered with CTest.
include(GoogleTest)
foreach(sub util analysis contact core scene record gap render render_engine app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
# app_view: the `spreadlab view` window (needs spreadlab_ui: GLFW + Dear ImGui); runs under its own Xvfb.
if(TARGET spreadlab_ui AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app_view/CMakeLists.txt)
  add_subdirectory(app_view)
endif()
