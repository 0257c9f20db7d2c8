# spreadlab_analysis: the analyses of analysis.md as pure functions on files (layer.csv,
# flow.csv, wake.csv, profile_*.csv, heap*.csv, summary.json). Depends on util only, so data from
# elsewhere goes through the same code. Plots: gnuplot (subprocess); images: libstb via util.
add_library(spreadlab_analysis STATIC
  csv.cpp layer_csv.cpp flow_csv.cpp patches.cpp jams.cpp deposit_fit.cpp profiles.cpp
  bursts.cpp segregation.cpp plots.cpp figures.cpp patch_map.cpp outputs.cpp run_analysis.cpp
  cross_run.cpp validation.cpp heap_angle.cpp)
target_include_directories(spreadlab_analysis PUBLIC ${SPREADLAB_ROOT})
target_link_libraries(spreadlab_analysis PUBLIC spreadlab_util nlohmann_json::nlohmann_json)
