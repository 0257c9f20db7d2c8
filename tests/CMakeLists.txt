# Tests mirror the source folders: tests/<folder>/ holds the tests of engine/<folder>/ (or
# render/, app/). Each sub-folder adds one GoogleTest executable registered with CTest.
# cli: the bad-input / interruption battery against the real executable (label `cli`).
# lammps: the LAMMPS export/run/import round trip against the real lmp (label `lammps`).
# fuzz: libFuzzer targets (clang only), built when SPREADLAB_FUZZ is ON.
include(GoogleTest)
option(SPREADLAB_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
foreach(sub util analysis contact body core scene record gap render render_engine app cli cluster lammps fuzz)
  if(sub STREQUAL "render" AND NOT TARGET spreadlab_render)
    continue()  # SPREADLAB_RENDER=OFF: no renderer to test
  endif()
  if(sub STREQUAL "fuzz" AND NOT SPREADLAB_FUZZ)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
# app_view: the `spreadlab view` window (needs spreadlab_ui: GLFW + Dear ImGui); runs under its own Xvfb.
if(TARGET spreadlab_ui AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app_view/CMakeLists.txt)
  add_subdirectory(app_view)
endif()
