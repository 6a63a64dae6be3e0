# Throughput and overhead benchmarks; bench/run runs them and writes docs/benchmarks.md.
# oneTBB is a peer to compare with, here only: the engine itself uses std::thread.
find_package(TBB REQUIRED)
add_executable(engine_bench engine_bench.cc)
target_link_libraries(engine_bench PRIVATE graspflow_stages graspflow_engine TBB::tbb)

add_executable(towel_bench towel_bench.cc)
target_link_libraries(towel_bench PRIVATE graspflow_stages graspflow_engine)
target_compile_definitions(towel_bench PRIVATE GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
