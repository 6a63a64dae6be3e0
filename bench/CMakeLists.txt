# Throughput and overhead benchmarks; bench/run runs them and writes docs/benchmarks.md.
add_executable(engine_bench engine_bench.cc)
target_link_libraries(engine_bench PRIVATE graspflow_stages graspflow_engine)
