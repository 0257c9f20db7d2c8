add_executable(test_analysis
  test_csv.cpp test_patches.cpp test_jams.cpp test_fits.cpp test_profiles.cpp test_bursts.cpp
  test_plots.cpp test_run.cpp test_fuzz_regressions.cpp test_validation.cpp test_heap_angle.cpp)
target_link_libraries(test_analysis PRIVATE spreadlab_analysis GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_analysis)
