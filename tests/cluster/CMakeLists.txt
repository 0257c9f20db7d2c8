# Beyond one machine (issue 11): the Slurm scheduler against a real single-node Slurm cluster
# that CTest starts and stops (fixture `slurm`: slurm_up.sh / slurm_down.sh, as root, from
# Debian's munge + slurm-wlm); the LAMMPS round trip is in tests/lammps (label `lammps`).
# Without root or the packages these tests fail; SPREADLAB_SKIP_SLURM=1 turns that into a skip
# (exit 77). Label `cluster`.
set(SLURM_DIR ${CMAKE_BINARY_DIR}/tests/cluster/slurm)
add_test(NAME cluster_slurm_up COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_up.sh ${SLURM_DIR})
add_test(NAME cluster_slurm_down COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_down.sh ${SLURM_DIR})
add_test(NAME cluster_slurm_sweep
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep.sh $<TARGET_FILE:spreadlab> ${SPREADLAB_ROOT})
set_tests_properties(cluster_slurm_up PROPERTIES FIXTURES_SETUP slurm SKIP_RETURN_CODE 77 LABELS cluster TIMEOUT 120)
set_tests_properties(cluster_slurm_down PROPERTIES FIXTURES_CLEANUP slurm LABELS cluster TIMEOUT 60)
set_tests_properties(cluster_slurm_sweep PROPERTIES FIXTURES_REQUIRED slurm SKIP_RETURN_CODE 77 LABELS cluster
  TIMEOUT 600 ENVIRONMENT "SLURM_CONF=${SLURM_DIR}/slurm.conf;SPREADLAB_CACHE=${CMAKE_BINARY_DIR}/tests/cluster/bed-cache")
