# Throughput and overhead benchmarks; bench/run runs them and writes docs/benchmarks.md.
# oneTBB is a peer to compare with, here only: the engine itself uses std::thread.
find_package(TBB REQUIRED)
add_executable(engine_bench engine_bench.cc)
target_link_libraries(engine_bench PRIVATE graspflow_stages graspflow_engine TBB::tbb)

add_executable(towel_bench towel_bench.cc)
target_link_libraries(towel_bench PRIVATE graspflow_stages graspflow_engine)
target_compile_definitions(towel_bench PRIVATE GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(lcm_bench lcm_bench.cc)
target_link_libraries(lcm_bench PRIVATE graspflow_stages graspflow_bus graspflow_engine)
target_include_directories(lcm_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(lcm_bench PRIVATE GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GRASPFLOW_ARM_DRIVER="$<TARGET_FILE:graspflow-arm-driver>"
  GRASPFLOW_GRIPPER_DRIVER="$<TARGET_FILE:graspflow-gripper-driver>")
add_dependencies(lcm_bench graspflow-arm-driver graspflow-gripper-driver)

add_executable(world_bench world_bench.cc)
target_link_libraries(world_bench PRIVATE graspflow_world nlohmann_json::nlohmann_json)
target_include_directories(world_bench PRIVATE ${PROJECT_SOURCE_DIR})

add_executable(tactile_bench tactile_bench.cc)
target_link_libraries(tactile_bench PRIVATE graspflow_tactile graspflow_engine nlohmann_json::nlohmann_json)
target_include_directories(tactile_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(tactile_bench PRIVATE GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(segment_bench segment_bench.cc)
target_link_libraries(segment_bench PRIVATE graspflow_stages graspflow_engine nlohmann_json::nlohmann_json)
target_include_directories(segment_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(segment_bench PRIVATE GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(hanging_bench hanging_bench.cc)
target_link_libraries(hanging_bench PRIVATE graspflow_stages graspflow_engine nlohmann_json::nlohmann_json)
target_include_directories(hanging_bench PRIVATE ${PROJECT_SOURCE_DIR})

add_executable(garment_bench garment_bench.cc)
target_link_libraries(garment_bench PRIVATE graspflow_stages graspflow_garment graspflow_sim graspflow_engine
                      nlohmann_json::nlohmann_json)
target_include_directories(garment_bench PRIVATE ${PROJECT_SOURCE_DIR})

add_executable(detector_bench detector_bench.cc)
target_link_libraries(detector_bench PRIVATE graspflow_detector graspflow_sim graspflow_stages graspflow_engine
                      nlohmann_json::nlohmann_json)
target_include_directories(detector_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(detector_bench PRIVATE GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
