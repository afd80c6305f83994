# Benchmarks are added here.

# Avatar render time per frame (issue 5): bench/render_bench.cpp.
find_package(benchmark REQUIRED)
add_executable(bench_render render_bench.cpp)
target_link_libraries(bench_render PRIVATE toonface_avatar benchmark::benchmark)
target_include_directories(bench_render PRIVATE ${PROJECT_SOURCE_DIR})
