find_package(GTest REQUIRED)
include(GoogleTest)

# Stages that exist only for the tests: probes that record what the engine hands them.
add_library(graspflow_test_stages OBJECT engine/test_stages.cc engine/run_graph.cc)
target_link_libraries(graspflow_test_stages PUBLIC graspflow_engine GTest::gtest)

add_executable(engine_tests
  engine/params_test.cc
  engine/graph_file_test.cc
  engine/scheduler_test.cc
  engine/metrics_test.cc
  engine/predict_test.cc
)
target_link_libraries(engine_tests PRIVATE graspflow_test_stages graspflow_stages graspflow_engine GTest::gtest_main)
gtest_discover_tests(engine_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS engine TIMEOUT 120)

# The perception stages on known answers and on the real data in ../shared/data.
add_executable(stage_tests
  stages/corners_test.cc
  stages/flow_test.cc
  stages/border_test.cc
  stages/stereo_test.cc
  stages/stereo_dir_test.cc
  stages/towel_corners_test.cc
  stages/segment_test.cc
  stages/localize_grasp_test.cc
  stages/video_test.cc
  stages/background_segment_test.cc
  stages/depth_test.cc
  stages/lowest_point_test.cc
  stages/stereo_calibration_test.cc
  stages/graspability_test.cc
  stages/depth_edges_test.cc
  stages/outline_points_test.cc
  stages/outline_selection_test.cc
  stages/report_test.cc
  stages/garment_stage_test.cc
)
target_link_libraries(stage_tests PRIVATE graspflow_test_stages graspflow_stages graspflow_engine GTest::gtest_main)
target_compile_definitions(stage_tests PRIVATE GRASPFLOW_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(stage_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS stages TIMEOUT 300)

# Simulated scenes and the evaluation's scoring.
add_executable(sim_tests sim/sim_test.cc sim/mixed_pile_test.cc eval/eval_test.cc eval/hanging_test.cc)
target_link_libraries(sim_tests PRIVATE graspflow_sim graspflow_eval GTest::gtest_main)
gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS sim TIMEOUT 300)

# The fabric classifier (source 003, section 2.2.2): features, ranking, votes, the model file,
# a train / eval round trip on a slice of ../shared/data/biotac-slide, and its two stages.
add_executable(tactile_tests tactile/tactile_test.cc tactile/fabric_stage_test.cc)
target_link_libraries(tactile_tests PRIVATE graspflow_test_stages graspflow_stages graspflow_tactile graspflow_engine
                      GTest::gtest_main)
target_include_directories(tactile_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(tactile_tests PRIVATE GRASPFLOW_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
gtest_discover_tests(tactile_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS tactile TIMEOUT 300)

# Rotated boxes (source 004, Algorithm 1): each overlap measure on box pairs worked by hand; a
# mixed pile's truth on disk.
add_executable(rotated_box_tests rotated_box/overlap_test.cc mixed/pile_test.cc mixed/average_precision_test.cc)
target_link_libraries(rotated_box_tests PRIVATE graspflow_rotated_box graspflow_mixed GTest::gtest_main)
gtest_discover_tests(rotated_box_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS rotated_box TIMEOUT 120)

# Source 004's detector on libtorch: Eq. 1 to 5, targets and losses on hand-set outputs, the model
# file, a tiny training run (loss lowered, seeded, resumed).
add_executable(detector_tests detector/detector_test.cc)
target_link_libraries(detector_tests PRIVATE graspflow_detector graspflow_sim GTest::gtest_main)
target_compile_definitions(detector_tests PRIVATE GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(detector_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS detector TIMEOUT 600)

# Spread garments (source 003, section 4.2): the costs on hand-made polygons, the dynamic
# programme against brute force, learning, the model file, matching drawn outlines.
add_executable(garment_tests garment/garment_test.cc)
target_link_libraries(garment_tests PRIVATE graspflow_garment GTest::gtest_main)
target_compile_definitions(garment_tests PRIVATE GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(garment_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS garment TIMEOUT 300)

# The folding procedure (source 000, Fig. 2): its state machine on scripted outcomes, and the
# ground-truth judge of a fold on hand-made cloth states; the untwist's rectangle fit on drawn silhouettes.
add_executable(fold_tests fold/procedure_test.cc fold/judge_test.cc fold/hanging_fit_test.cc fold/truth_picture_test.cc)
target_link_libraries(fold_tests PRIVATE graspflow_fold graspflow_bus GTest::gtest_main)
target_include_directories(fold_tests PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(fold_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fold TIMEOUT 120)

# The robot cell's physics: grasps, release, pull-taut, the cameras.
add_executable(world_tests world/cell_test.cc)
target_link_libraries(world_tests PRIVATE graspflow_world GTest::gtest_main)
target_compile_definitions(world_tests PRIVATE GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(world_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS world TIMEOUT 300)

# The graspflow command as a user runs it: a real process, real files, real signals.
add_executable(cli_tests cli/cli_test.cc)
target_link_libraries(cli_tests PRIVATE nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs opencv_videoio GTest::gtest_main)
target_include_directories(cli_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(cli_tests PRIVATE
  GRASPFLOW_BIN="$<TARGET_FILE:graspflow>"
  GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_tests graspflow)
gtest_discover_tests(cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli TIMEOUT 300)

# LCM inside one process (memq://): signing and the guard, codecs, publish/capture and
# statistics; with them grasp.filter and the simulated backends, which share its libraries.
add_executable(bus_tests lcm/scratch.cc lcm/signing_test.cc lcm/codec_test.cc lcm/lcm_stages_test.cc lcm/decode_fuzz_test.cc lcm/limits_test.cc
               lcm/split_plan_test.cc lcm/wire_test.cc
               stages/grasp_filter_test.cc drivers/backends_test.cc
               ${PROJECT_SOURCE_DIR}/drivers/arm/simulated_arm.cc
               ${PROJECT_SOURCE_DIR}/drivers/gripper/simulated_gripper.cc)
target_link_libraries(bus_tests PRIVATE graspflow_test_stages graspflow_stages graspflow_driver_common
                      graspflow_engine GTest::gtest_main)
target_include_directories(bus_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bus_tests PRIVATE GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(bus_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS lcm TIMEOUT 120)

# Real processes over LCM on loopback: the drivers, graspflow run, lcm-logger, Java.
find_package(Java 17 REQUIRED COMPONENTS Development)
set(java_test_dir ${CMAKE_CURRENT_BINARY_DIR}/java)
add_custom_command(
  OUTPUT ${java_test_dir}/DecodeCheck.class
  COMMAND ${CMAKE_COMMAND} -E make_directory ${java_test_dir}
  COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${GRASPFLOW_MSGS_JAR}:${GRASPFLOW_LCM_JAVA_JAR} -d ${java_test_dir}
          ${CMAKE_CURRENT_SOURCE_DIR}/lcm/DecodeCheck.java
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lcm/DecodeCheck.java graspflow_msgs_jar ${GRASPFLOW_MSGS_JAR}
  COMMENT "javac DecodeCheck.java")
add_custom_target(java_decode_check ALL DEPENDS ${java_test_dir}/DecodeCheck.class)

add_executable(lcm_integration_tests lcm/drivers_test.cc lcm/tactile_live_test.cc lcm/provenance_test.cc lcm/split_test.cc)
target_link_libraries(lcm_integration_tests PRIVATE graspflow_driver_common nlohmann_json::nlohmann_json GTest::gtest_main)
target_include_directories(lcm_integration_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(lcm_integration_tests PRIVATE
  GRASPFLOW_BIN="$<TARGET_FILE:graspflow>"
  GRASPFLOW_ARM_DRIVER="$<TARGET_FILE:graspflow-arm-driver>"
  GRASPFLOW_GRIPPER_DRIVER="$<TARGET_FILE:graspflow-gripper-driver>"
  GRASPFLOW_MSGS_JAR="${GRASPFLOW_MSGS_JAR}"
  GRASPFLOW_LCM_JAVA_JAR="${GRASPFLOW_LCM_JAVA_JAR}"
  GRASPFLOW_JAVA_TEST_DIR="${java_test_dir}"
  GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(lcm_integration_tests graspflow graspflow-arm-driver graspflow-gripper-driver java_decode_check)
gtest_discover_tests(lcm_integration_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS lcm_integration TIMEOUT 300)

# The robot cell over real LCM: graspflow-world, the four drivers, graspflow run and the demo.
add_executable(world_integration_tests lcm/world_test.cc)
target_link_libraries(world_integration_tests PRIVATE graspflow_world graspflow_driver_common
                      nlohmann_json::nlohmann_json GTest::gtest_main)
target_include_directories(world_integration_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(world_integration_tests PRIVATE
  GRASPFLOW_BIN="$<TARGET_FILE:graspflow>"
  GRASPFLOW_WORLD="$<TARGET_FILE:graspflow-world>"
  GRASPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GRASPFLOW_WORLD_DEMO="$<TARGET_FILE:graspflow-world-demo>"
  GRASPFLOW_ARM_DRIVER="$<TARGET_FILE:graspflow-arm-driver>"
  GRASPFLOW_GRIPPER_DRIVER="$<TARGET_FILE:graspflow-gripper-driver>")
add_dependencies(world_integration_tests graspflow graspflow-world graspflow-world-demo graspflow-arm-driver
                 graspflow-gripper-driver)
gtest_discover_tests(world_integration_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS lcm_integration TIMEOUT 400)
