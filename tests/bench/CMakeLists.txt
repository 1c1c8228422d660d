# Performance tools, not tests: nothing here is timed by ctest.
#   aw_microbench        Google Benchmark per stage at three sizes (when libbenchmark is found);
#                        ctest only runs it once with a tiny min time to check it does not crash.
#   aw_callgrind_detect  runs the frame-local pipeline on raw gray frames from a file (written by
#                        `aerowatch dump-gray`), for `valgrind --tool=callgrind`; it must not
#                        depend on libopencv_videoio (valgrind 3.19 dies on it), hence --as-needed.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(aw_microbench micro_bench.cpp)
  target_link_libraries(aw_microbench PRIVATE aerowatch_core benchmark::benchmark aw_warnings)
  add_test(NAME aw_microbench_smoke
           COMMAND aw_microbench --benchmark_min_time=0.0001 --benchmark_filter=/640/)
else()
  message(STATUS "Google Benchmark not found: aw_microbench is not built")
endif()

add_executable(aw_callgrind_detect callgrind_detect.cpp)
target_link_libraries(aw_callgrind_detect PRIVATE aerowatch_core aw_warnings)
target_link_options(aw_callgrind_detect PRIVATE -Wl,--as-needed)
