# Observers of a run (flow, wake, profiles, layer), snapshots, and the run driver.
file(GLOB RECORD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(spreadlab_record STATIC ${RECORD_SOURCES})
target_include_directories(spreadlab_record PUBLIC ${SPREADLAB_ROOT})
target_link_libraries(spreadlab_record PUBLIC spreadlab_scene spreadlab_core nlohmann_json::nlohmann_json)
# The source commit in each run's summary.json (read again at every configure, i.e. every
# scripts/build.sh; "+dirty" when the tree had uncommitted changes; "unknown" without git).
execute_process(COMMAND git -C ${SPREADLAB_ROOT} describe --always --dirty=+dirty --abbrev=12
                OUTPUT_VARIABLE SPREADLAB_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE git_rc)
if(NOT git_rc EQUAL 0 OR SPREADLAB_GIT_COMMIT STREQUAL "")
  set(SPREADLAB_GIT_COMMIT unknown)
endif()
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/session.cpp PROPERTIES
                            COMPILE_DEFINITIONS SPREADLAB_GIT_COMMIT="${SPREADLAB_GIT_COMMIT}")
