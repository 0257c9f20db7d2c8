# The command-line battery (tests/cli/bad_inputs.sh) against the built executable: bad inputs
# (exit 2, one line, nothing written), unwritable outputs, a full disk, SIGTERM / SIGKILL and
# --resume. Label `cli`; ~1-3 minutes. The bed cache lives in the build tree so that reruns
# skip the pour.
add_test(NAME cli_bad_inputs
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs.sh $<TARGET_FILE:spreadlab> ${SPREADLAB_ROOT})
set_tests_properties(cli_bad_inputs PROPERTIES LABELS cli TIMEOUT 600
  ENVIRONMENT "SPREADLAB_CACHE=${CMAKE_BINARY_DIR}/tests/cli/bed-cache")

# CI's short bench (issue 7): `spreadlab bench --scene spheres-1k` runs and reports; no time asserted.
add_test(NAME cli_bench_smoke COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_smoke.sh $<TARGET_FILE:spreadlab>)
set_tests_properties(cli_bench_smoke PROPERTIES LABELS "cli;bench" TIMEOUT 300)
