# Three targets:
#  - ar-microbench: the Google Benchmark micro-benchmarks, one benchmarks/*_bench.cpp file each;
#  - ar_opencv_peer + ar_bench_tests: the OpenCV CPU peer of SPEC.md sections 3-8 and its tests
#    against the double reference of tests/support, and the tests of the harness's /proc/stat reading;
#  - ar-bench: the harness (benchmarks/ar_bench_main.cpp + benchmarks/harness/*.cpp) that times
#    whole frames, the module's passes and the peer on the same G-buffer.
find_package(benchmark REQUIRED CONFIG)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)

file(GLOB AR_MICROBENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
if(AR_MICROBENCH_SOURCES)
  add_executable(ar-microbench ${AR_MICROBENCH_SOURCES})
  target_link_libraries(ar-microbench PRIVATE apparent_relief benchmark::benchmark benchmark::benchmark_main)
  target_compile_options(ar-microbench PRIVATE ${AR_WARNINGS})
endif()

add_library(ar_opencv_peer STATIC ${CMAKE_CURRENT_SOURCE_DIR}/opencv_peer/opencv_peer.cpp)
target_include_directories(ar_opencv_peer SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(ar_opencv_peer PUBLIC apparent_relief ${OpenCV_LIBS})
# -fno-math-errno lets the per-pixel loops vectorize std::sqrt; nothing reads errno.
# No errno and no FP traps (the peer uses neither) let GCC if-convert and vectorize the
# per-pixel loops; results are unchanged (IEEE arithmetic, no fast-math).
target_compile_options(ar_opencv_peer PRIVATE ${AR_WARNINGS} -fno-math-errno -fno-trapping-math)

file(GLOB AR_HARNESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/harness/*.cpp)
add_executable(ar-bench ${CMAKE_CURRENT_SOURCE_DIR}/ar_bench_main.cpp ${AR_HARNESS_SOURCES})
target_link_libraries(ar-bench PRIVATE apparent_relief ar_opencv_peer CLI11::CLI11)
target_compile_options(ar-bench PRIVATE ${AR_WARNINGS})
target_compile_definitions(ar-bench PRIVATE AR_SOURCE_DIR="${AR_SOURCE_DIR}")

if(AR_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(ar_bench_tests
    ${CMAKE_CURRENT_SOURCE_DIR}/opencv_peer/test_opencv_peer.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_cpu_time.cpp
    ${AR_SOURCE_DIR}/tests/support/reference.cpp
    ${AR_SOURCE_DIR}/tests/support/random_gbuffer.cpp)
  target_link_libraries(ar_bench_tests PRIVATE ar_opencv_peer GTest::gtest GTest::gtest_main)
  target_compile_options(ar_bench_tests PRIVATE ${AR_WARNINGS})
  gtest_discover_tests(ar_bench_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endif()

# ar-bench --start: two child processes (cold caches, then warm), the table row and the JSON
# figures (the values are timings, so only their presence and shape are checked).
if(AR_BUILD_TESTS)
  add_test(NAME ArBench.StartOfAFreshProcessColdAndWarm
           COMMAND ar-bench --start --resolutions 64x64 --sigmas 2 --lod off --no-peer --no-curvature --repeats 1
                   --warmup 0 --markdown /dev/stdout)
  set_tests_properties(ArBench.StartOfAFreshProcessColdAndWarm PROPERTIES TIMEOUT 300 FAIL_REGULAR_EXPRESSION "error:|failed"
    PASS_REGULAR_EXPRESSION "\\| 1280×720 \\| [0-9]+ \\| [0-9]+ \\| [0-9]+ \\| [0-9]+ \\| [0-9.]+ \\| [0-9.]+ \\| [0-9]+ KiB \\|")
endif()

# ar-bench's curvature rows: wall times per thread count and the CPU split of a call (user /
# kernel, getrusage); timings, so only the row's shape is checked.
if(AR_BUILD_TESTS)
  add_test(NAME ArBench.CurvatureRowsWithTheCpuSplit
           COMMAND ar-bench --resolutions 64x64 --sigmas 2 --lod off --no-peer --meshes scene-10k --styles cel
                   --repeats 1 --warmup 0 --markdown /dev/stdout)
  set_tests_properties(ArBench.CurvatureRowsWithTheCpuSplit PROPERTIES TIMEOUT 300 FAIL_REGULAR_EXPRESSION "error:|failed"
    PASS_REGULAR_EXPRESSION "\\| scene-10k \\| [0-9]+ \\| [0-9]+ \\| [0-9.]+ \\[[0-9.]+–[0-9.]+\\] \\| [0-9.]+ \\[[0-9.]+–[0-9.]+\\] \\| [0-9.]+× \\| [0-9.]+ / [0-9.]+ \\| [0-9.]+ / [0-9.]+ \\|")
endif()

# ar-bench --dump: ar-dump as a child, its stage lines parsed into the table (timings: only the
# row's presence and shape are checked).
if(AR_BUILD_TESTS AND AR_BUILD_TOOLS)
  add_test(NAME ArBench.FrameDumperStages
           COMMAND ar-bench --dump --resolutions 64x48 --sigmas 2 --lod off --no-peer --no-curvature --repeats 1
                   --warmup 0 --markdown /dev/stdout)
  set_tests_properties(ArBench.FrameDumperStages PROPERTIES TIMEOUT 300 FAIL_REGULAR_EXPRESSION "error:|failed"
    PASS_REGULAR_EXPRESSION "\\| 64×48 \\| 6 \\| [0-9]+ \\| [0-9]+ \\| [0-9]+ \\| [0-9]+ \\| [0-9]+ \\| [0-9]+ \\| [0-9]+ \\| [0-9.]+ \\| [1-9][0-9]* \\| [0-9]+ \\| [0-9.]+ \\|")
endif()

# ar-bench --filters: the fast mode's rows are labelled, skipped where it changes no scale
# (σ = 2), counted in the descriptor column (non-zero), and within its budget of the exact
# OpenCV peer (max |ΔS| printed as e-03 or smaller).
if(AR_BUILD_TESTS)
  add_test(NAME ArBench.PyramidRowsAreLabelledCountedAndWithinBudget
           COMMAND ar-bench --resolutions 96x64 --sigmas 2,8 --lod off --filters exact,pyramid --no-curvature
                   --repeats 1 --warmup 0 --markdown /dev/stdout)
  set_tests_properties(ArBench.PyramidRowsAreLabelledCountedAndWithinBudget PROPERTIES TIMEOUT 300
    FAIL_REGULAR_EXPRESSION "error:|failed|σ = 2, pyramid"
    PASS_REGULAR_EXPRESSION "σ = 8, pyramid \\| cel \\| [^|]+\\| [^|]+\\| ([1-9][0-9.]*|0\\.[0-9]*[1-9][0-9]*) \\[[^|]+\\| [^|]+\\| [^|]+\\| [^|]+\\| [^|]+\\| [0-9.]+e-0[3-9] \\|")
endif()

# ar-bench --paired: both pairs of the issue's ratios (σ = 8 fast and LOD 4 fast over σ = 2)
# measured in alternation, each row with its frames, descriptors and ratios (timings: only the
# rows' presence and shape are checked).
if(AR_BUILD_TESTS)
  add_test(NAME ArBench.PairedRatiosFromAlternatingFrames
           COMMAND ar-bench --paired --resolutions 96x64 --sigmas 2 --lod off --filters exact --no-peer --no-curvature
                   --repeats 2 --warmup 0 --markdown /dev/stdout)
  set_tests_properties(ArBench.PairedRatiosFromAlternatingFrames PROPERTIES TIMEOUT 300 FAIL_REGULAR_EXPRESSION "error:|failed"
    PASS_REGULAR_EXPRESSION "\\| σ = 2 \\| σ = 8, pyramid \\| [^|]+\\| [^|]+\\| \\*\\*[0-9.]+ \\[[0-9.]+–[0-9.]+\\]\\*\\* \\| [^|]+\\| [^|]+\\| \\*\\*[0-9.]+ \\[[0-9.]+–[0-9.]+\\]\\*\\* \\|\n\\| scene-60k \\| 96×64 \\| cel \\| σ = 2 \\| LOD 4 \\(1–8, focus\\), pyramid \\| [^|]+\\| [^|]+\\| \\*\\*[0-9.]+ \\[")
endif()
