# Writes OUT, a header defining SPREADLAB_GIT_COMMIT as `git describe` of SRC ("+dirty" when the
# tree had uncommitted changes; "unknown" without git), and only when that changed, so that a
# build recompiles session.cpp only after a commit. Run at every build (cmake -P, from the
# spreadlab_git_commit target of CMakeLists.txt): a configure-time value went stale in builds
# that were not configured again.
execute_process(COMMAND git -C ${SRC} describe --always --dirty=+dirty --abbrev=12
                OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR commit STREQUAL "")
  set(commit unknown)
endif()
set(text "// written by engine/record/git_commit.cmake at each build\n#define SPREADLAB_GIT_COMMIT \"${commit}\"\n")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUT} "${text}")
endif()
