# The LAMMPS export/import round trip of issue 11 (label `lammps`): export a small CI variant,
# run it with `mpirun -np 2 lmp`, import, analyse, compare the deposited volume with spreadlab's
# own runs over 3 seeds. Fails without lmp/mpirun unless SPREADLAB_SKIP_LAMMPS=1 (skip, 77).
add_test(NAME lammps_roundtrip
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lammps_roundtrip.sh $<TARGET_FILE:spreadlab> ${SPREADLAB_ROOT})
set_tests_properties(lammps_roundtrip PROPERTIES SKIP_RETURN_CODE 77 LABELS lammps TIMEOUT 600
  ENVIRONMENT "SPREADLAB_CACHE=${CMAKE_BINARY_DIR}/tests/lammps/bed-cache")
