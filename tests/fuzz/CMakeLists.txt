# Fuzz targets (SPREADLAB_FUZZ=ON): the scene loader and the layer/flow CSV readers.
# With clang (Debian: apt-get install clang libclang-rt-14-dev) each target is a libFuzzer
# binary fuzz_<name>; configure e.g.
#   CXX=clang++ cmake -S . -B build-fuzz -DSPREADLAB_FUZZ=ON -DSPREADLAB_RENDER=OFF
#   cmake --build build-fuzz --target fuzz_scene fuzz_layer_csv fuzz_flow_csv
#   build-fuzz/bin/fuzz_scene -max_total_time=600 tests/fuzz/corpus/scene
# With another compiler the same targets are built as corpus replayers (replay_main.cpp).
# Either way CTest replays each corpus (label `fuzz`), so crashes found once stay fixed.
# The observation reader (engine/gap/observations.cpp) gets a target when engine/gap exists.
set(FUZZ_ROOT ${SPREADLAB_ROOT})
set(FUZZ_SRC_scene engine/scene/scene.cpp engine/scene/scene_schema.cpp)
set(FUZZ_SRC_layer_csv engine/analysis/csv.cpp engine/analysis/layer_csv.cpp)
set(FUZZ_SRC_flow_csv engine/analysis/csv.cpp engine/analysis/flow_csv.cpp)
set(FUZZ_NAMES scene layer_csv flow_csv)
set(FUZZ_LIB_scene spreadlab_scene)
set(FUZZ_LIB_layer_csv spreadlab_analysis)
set(FUZZ_LIB_flow_csv spreadlab_analysis)
set(FUZZ_LIB_observations spreadlab_gap)
if(TARGET spreadlab_gap AND EXISTS ${FUZZ_ROOT}/engine/gap/observations.cpp)
  # observations.cpp is instrumented; what else it calls comes from the libraries.
  set(FUZZ_SRC_observations engine/gap/observations.cpp)
  list(APPEND FUZZ_NAMES observations)
endif()
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(FUZZ_LIBFUZZER ON)
else()
  set(FUZZ_LIBFUZZER OFF)
  message(STATUS "SPREADLAB_FUZZ: ${CMAKE_CXX_COMPILER_ID} has no libFuzzer; building corpus replayers")
endif()
foreach(name ${FUZZ_NAMES})
  set(abs_srcs "")
  foreach(src ${FUZZ_SRC_${name}})
    list(APPEND abs_srcs ${FUZZ_ROOT}/${src})
  endforeach()
  set(tgt fuzz_${name})
  if(FUZZ_LIBFUZZER)
    add_executable(${tgt} fuzz_${name}.cpp ${abs_srcs})
    # -fno-sanitize-recover: undefined behaviour is a crash the fuzzer keeps, not a log line
    target_compile_options(${tgt} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                           -fno-omit-frame-pointer -g)
    target_link_options(${tgt} PRIVATE -fsanitize=fuzzer,address,undefined)
    set(replay_args -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  else()
    # A replayer needs no fuzzer instrumentation: it links the libraries (instrumented by the
    # sanitizer build's flags) instead of compiling their sources a second time.
    add_executable(${tgt} fuzz_${name}.cpp replay_main.cpp)
    target_link_libraries(${tgt} PRIVATE ${FUZZ_LIB_${name}})
    set(replay_args ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  endif()
  target_include_directories(${tgt} PRIVATE ${FUZZ_ROOT})
  target_link_libraries(${tgt} PRIVATE nlohmann_json::nlohmann_json)
  if(name STREQUAL "scene")
    target_link_libraries(${tgt} PRIVATE tomlplusplus::tomlplusplus)
  elseif(name STREQUAL "observations")
    target_link_libraries(${tgt} PRIVATE spreadlab_analysis spreadlab_util)
  endif()
  add_test(NAME fuzz_replay_${name} COMMAND ${tgt} ${replay_args})
  set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS fuzz TIMEOUT 120)
endforeach()
