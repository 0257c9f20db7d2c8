# Observers of a run (flow, wake, profiles, layer), snapshots, and the run driver.
file(GLOB RECORD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(spreadlab_record STATIC ${RECORD_SOURCES})
target_include_directories(spreadlab_record PUBLIC ${SPREADLAB_ROOT})
target_link_libraries(spreadlab_record PUBLIC spreadlab_scene spreadlab_core nlohmann_json::nlohmann_json)
# The source commit in each run's summary.json: git_commit.h, written at every build by
# git_commit.cmake (rewritten only when the commit changed).
add_custom_target(spreadlab_git_commit
                  COMMAND ${CMAKE_COMMAND} -DSRC=${SPREADLAB_ROOT} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/git_commit.h
                          -P ${CMAKE_CURRENT_SOURCE_DIR}/git_commit.cmake
                  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/git_commit.h
                  COMMENT "The source commit (git_commit.h)" VERBATIM)
add_dependencies(spreadlab_record spreadlab_git_commit)
target_include_directories(spreadlab_record PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
