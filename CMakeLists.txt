cmake_minimum_required(VERSION 3.25)
project(graspflow VERSION 0.1.0 LANGUAGES CXX)

# One build for the engine, the stages, the command, the tests and the benchmarks.
# Options select the sanitizer builds that .ci/run makes beside the plain one.
option(GRASPFLOW_TSAN "Build with ThreadSanitizer" OFF)
option(GRASPFLOW_ASAN "Build with AddressSanitizer and UBSan" OFF)
option(GRASPFLOW_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GRASPFLOW_BUILD_BENCH "Build the benchmarks in bench/" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)

if(GRASPFLOW_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(GRASPFLOW_ASAN)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio video calib3d ximgproc optflow ml flann)
# Boost.Math (header-only): the chi-squared distribution behind the tactile features' p-values.
find_package(Boost 1.74 REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
# Bullet's single-precision build (bullet.pc); its CMake config file names no imported targets.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
# LCM ships no CMake config (its lcm.pc needs libglib2.0-dev); libccd's config misreports its
# version, so both come through pkg-config.
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
pkg_check_modules(CCD REQUIRED IMPORTED_TARGET ccd)
find_package(OpenSSL REQUIRED)

# The LCM message types: generated C++ headers (graspflow_msgs) and graspflow_msgs.jar.
add_subdirectory(msgs)

# The engine knows nothing of cloth: packets, ports, stages, queues, scheduler, graph files, metrics.
add_library(graspflow_engine STATIC
  engine/diagnostics.cc
  engine/params.cc
  engine/contract.cc
  engine/registry.cc
  engine/graph_file.cc
  engine/graph.cc
  engine/metrics.cc
  engine/predict.cc
  engine/trace.cc
  engine/scheduler.cc
)
target_include_directories(graspflow_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(graspflow_engine PUBLIC Threads::Threads yaml-cpp nlohmann_json::nlohmann_json)

# Simulated scenes: cloth (Bullet soft bodies), a z-buffered rasterizer, ground truth.
add_library(graspflow_sim STATIC
  sim/cloth.cc
  sim/cloth_world.cc
  sim/render.cc
  sim/noise.cc
  sim/depth_sensor.cc
  sim/scene.cc
  sim/catalogue.cc
  sim/spread_garment.cc
  sim/textures.cc
  sim/mixed_pile.cc
)
target_include_directories(graspflow_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(graspflow_sim SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(graspflow_sim PUBLIC graspflow_garment graspflow_mixed ${OpenCV_LIBS} PkgConfig::BULLET Eigen3::Eigen)

# Scoring a detector against ground truth (source 000, section V), and the data sets it reads.
add_library(graspflow_eval STATIC
  eval/matching.cc
  eval/harris.cc
  eval/dataset.cc
  eval/outline.cc
  eval/flow_error.cc
  eval/hanging.cc
)
target_link_libraries(graspflow_eval PUBLIC graspflow_engine ${OpenCV_LIBS})
target_include_directories(graspflow_eval SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# Fabric classification from tactile recordings (source 003, section 2.2.2): reading BioTac
# recordings, contact, features, p-value ranking, one-versus-one SVMs.
add_library(graspflow_tactile STATIC
  tactile/biotac_csv.cc
  tactile/contact.cc
  tactile/features.cc
  tactile/ranking.cc
  tactile/classifier.cc
  tactile/training.cc
  tactile/message.cc
)
target_include_directories(graspflow_tactile PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(graspflow_tactile SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(graspflow_tactile PUBLIC graspflow_engine graspflow_msgs ${OpenCV_LIBS} Boost::headers)

# Spread garments (source 003, section 4.2): polygonal models learned from outlines, their
# matching to a contour by dynamic programming, folded models, and outlines drawn at random.
add_library(graspflow_garment STATIC garment/model.cc garment/contour.cc garment/matching.cc garment/outlines.cc
            garment/folded.cc garment/edge_grasp.cc garment/dataset.cc)
target_include_directories(graspflow_garment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(graspflow_garment SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(graspflow_garment PUBLIC graspflow_engine yaml-cpp ${OpenCV_LIBS})

# Rotated bounding boxes (source 004, section III-B): the box's form, and how two of them overlap
# (ArIoU, RIoU, their generalised forms and losses, the exact IoU by polygon intersection).
add_library(graspflow_rotated_box STATIC rotated_box/overlap.cc)
target_include_directories(graspflow_rotated_box PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(graspflow_rotated_box SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(graspflow_rotated_box PUBLIC ${OpenCV_LIBS})

# Objects mixed with towels (source 004): what is true of each object of a pile, and the data set
# of such piles on disk.
add_library(graspflow_mixed STATIC mixed/pile.cc mixed/average_precision.cc mixed/draw.cc)
target_include_directories(graspflow_mixed PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(graspflow_mixed PUBLIC graspflow_engine graspflow_rotated_box yaml-cpp ${OpenCV_LIBS})

# Source 004's rotated-box detector on libtorch (Debian's libtorch-dev, 1.13; its headers build
# as C++20 with this compiler): the network, Eq. 1 to 5, the losses of Table 1, training, inference.
find_package(Torch REQUIRED)
add_library(graspflow_detector STATIC detector/network.cc detector/training.cc detector/inference.cc)
target_include_directories(graspflow_detector PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(graspflow_detector PUBLIC graspflow_mixed ${TORCH_LIBRARIES} ${OpenCV_LIBS})
# Its stage, apart from graspflow_stages so that only what runs the detector loads libtorch.
add_library(graspflow_detector_stages OBJECT stages/detect/rotated_boxes.cc)
target_link_libraries(graspflow_detector_stages PUBLIC graspflow_stages graspflow_detector)

# The towel-folding procedure of source 000 (section IV, Fig. 2): its state machine, declared
# once, and the ground-truth judge of a fold (docs/folding.md).
add_library(graspflow_fold STATIC fold/procedure.cc fold/judge.cc fold/messages.cc fold/hanging_fit.cc
            fold/truth_picture.cc)
target_include_directories(graspflow_fold PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(graspflow_fold SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(graspflow_fold PUBLIC graspflow_msgs ${OpenCV_LIBS})

# LCM: the shared connections, command signing, the statistics channel.
add_library(graspflow_bus STATIC
  bus/bus.cc
  bus/signing.cc
  bus/stats_publisher.cc
  bus/lcm_section.cc
  bus/heartbeat.cc
  bus/signed_screen.cc
  bus/provenance.cc
)
target_link_libraries(graspflow_bus PUBLIC graspflow_engine graspflow_msgs PkgConfig::LCM OpenSSL::Crypto)

# Stages register themselves by type name from static initialisers, so they are an OBJECT
# library: its object files are linked whole and no registration is dropped by the linker.
add_library(graspflow_stages OBJECT
  stages/debug/counter.cc
  stages/debug/busy.cc
  stages/debug/check_order.cc
  stages/debug/fail_on.cc
  stages/debug/join.cc
  stages/debug_images.cc
  stages/camera_mount.cc
  stages/capture/stereo_dir.cc
  stages/capture/stereo_calibration.cc
  stages/capture/video.cc
  stages/capture/grip_track.cc
  stages/capture/rgbd_dir.cc
  stages/capture/image_dir.cc
  stages/capture/flat_towel.cc
  stages/capture/synthetic_towel.cc
  stages/segment/chroma_key.cc
  stages/segment/background.cc
  stages/segment/depth_cone.cc
  stages/segment/table.cc
  stages/garment/landmarks.cc
  stages/flow/two_way.cc
  stages/flow/dis.cc
  stages/flow/farneback.cc
  stages/flow/deep.cc
  stages/flow/truth.cc
  stages/border/score.cc
  stages/corners/ransac.cc
  stages/stereo/sgbm.cc
  stages/localize/plane.cc
  stages/grasp/corner.cc
  stages/grasp/collision.cc
  stages/grasp/filter.cc
  stages/grasp/lowest_point.cc
  stages/grasp/graspability.cc
  stages/grasp/depth_edges.cc
  stages/grasp/outline_points.cc
  stages/grasp/outline.cc
  stages/grasp/outline_selection.cc
  stages/lcm_codec.cc
  stages/publish/lcm.cc
  stages/capture/lcm.cc
  stages/capture/lcm_stereo.cc
  stages/capture/lcm_rgbd.cc
  stages/act/grasp.cc
  stages/report/results.cc
  stages/report/describe.cc
  stages/capture/tactile.cc
  stages/classify/fabric.cc
  # A graph split over processes: its parts, their graphs and the links' ends (split/plan.h).
  split/plan.cc
  split/part_graph.cc
  split/link.cc
)
target_link_libraries(graspflow_stages PUBLIC graspflow_engine graspflow_sim graspflow_bus graspflow_tactile graspflow_garment graspflow_mixed ${OpenCV_LIBS}
                      Eigen3::Eigen PkgConfig::CCD)
target_include_directories(graspflow_stages SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

add_executable(graspflow
  cli/main.cc
  cli/commands.cc
  cli/progress.cc
  cli/synth.cc
  cli/eval.cc
  cli/lcm_tools.cc
  cli/tactile.cc
  cli/trace.cc
  cli/fold.cc
  cli/garments.cc
  cli/hanging.cc
  cli/mixed.cc
  cli/detector.cc
)
target_link_libraries(graspflow PRIVATE graspflow_stages graspflow_detector_stages graspflow_detector graspflow_garment graspflow_tactile graspflow_fold graspflow_fold_cell graspflow_unfold_cell graspflow_eval
                      graspflow_sim graspflow_bus graspflow_engine CLI11::CLI11)
# Where `graspflow spy` finds the jar of our types (GRASPFLOW_MSGS_JAR in the environment wins).
target_compile_definitions(graspflow PRIVATE GRASPFLOW_MSGS_JAR="${GRASPFLOW_MSGS_JAR}"
                           GRASPFLOW_LCM_JAVA_JAR="${GRASPFLOW_LCM_JAVA_JAR}")

# The driver processes, each its own executable with a simulated backend.
add_library(graspflow_driver_common STATIC
  drivers/common/activity_trace.cc
  drivers/common/guard.cc
  drivers/common/runtime.cc
  drivers/client/robot_client.cc
)
target_link_libraries(graspflow_driver_common PUBLIC graspflow_bus CLI11::CLI11)
add_executable(graspflow-arm-driver drivers/arm/main.cc drivers/arm/simulated_arm.cc)
target_link_libraries(graspflow-arm-driver PRIVATE graspflow_driver_common)
add_executable(graspflow-gripper-driver drivers/gripper/main.cc drivers/gripper/simulated_gripper.cc
               drivers/gripper/simulated_fingertip.cc)
target_link_libraries(graspflow-gripper-driver PRIVATE graspflow_driver_common graspflow_tactile)

# The simulated robot cell (docs/world.md): its physics and cameras, and the process around them.
add_library(graspflow_world STATIC world/cell.cc world/messages.cc world/client.cc world/live_graph.cc)
target_link_libraries(graspflow_world PUBLIC graspflow_sim graspflow_bus)
# A folding trial in the cell: the procedure's steps through the drivers, its eyes a graph.
add_library(graspflow_fold_cell STATIC fold/cell_trial.cc)
# Its stage helpers (image decoding, the tool pose of a grasp) come from graspflow_stages, which
# the executable links whole.
target_link_libraries(graspflow_fold_cell PUBLIC graspflow_fold graspflow_world graspflow_driver_common graspflow_engine)
# Source 003's lowest-point regrasp in the cell: the same drivers and world, its eyes a graph.
add_library(graspflow_unfold_cell STATIC unfold/lowest_point_trial.cc)
target_link_libraries(graspflow_unfold_cell PUBLIC graspflow_world graspflow_driver_common graspflow_engine)
add_executable(graspflow-world world/main.cc)
target_link_libraries(graspflow-world PRIVATE graspflow_world graspflow_driver_common)
add_executable(graspflow-world-demo world/demo.cc)
target_link_libraries(graspflow-world-demo PRIVATE graspflow_world graspflow_driver_common)

if(GRASPFLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRASPFLOW_BUILD_BENCH)
  add_subdirectory(bench)
endif()
