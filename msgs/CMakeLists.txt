# graspflow's LCM types (package graspflow_msgs): C++ headers for the engine and the drivers,
# and a jar for lcm-spy and any Java tool. Both are generated at build time from msgs/*.lcm.
find_program(LCM_GEN lcm-gen REQUIRED)
find_package(Java 17 REQUIRED COMPONENTS Development)
set(GRASPFLOW_LCM_JAVA_JAR /usr/share/java/lcm.jar CACHE FILEPATH "LCM's Java runtime (liblcm-java)")
if(NOT EXISTS ${GRASPFLOW_LCM_JAVA_JAR})
  message(FATAL_ERROR "${GRASPFLOW_LCM_JAVA_JAR} is missing: install liblcm-java (tools/install-deps)")
endif()

file(GLOB GRASPFLOW_LCM_TYPES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(cpp_dir ${CMAKE_CURRENT_BINARY_DIR}/cpp)
set(java_dir ${CMAKE_CURRENT_BINARY_DIR}/java)
set(class_dir ${CMAKE_CURRENT_BINARY_DIR}/classes)
set(headers "")
set(java_sources "")
foreach(type_file ${GRASPFLOW_LCM_TYPES})
  get_filename_component(type ${type_file} NAME_WE)
  list(APPEND headers ${cpp_dir}/graspflow_msgs/${type}.hpp)
  list(APPEND java_sources ${java_dir}/graspflow_msgs/${type}.java)
endforeach()

add_custom_command(
  OUTPUT ${headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${cpp_dir}
  COMMAND ${LCM_GEN} -x --cpp-std c++11 --cpp-hpath ${cpp_dir} ${GRASPFLOW_LCM_TYPES}
  # LCM 1.3.1's decoders use a length or count before checking it: harden_decoders.cmake says how.
  COMMAND ${CMAKE_COMMAND} -DDIR=${cpp_dir} -P ${CMAKE_CURRENT_SOURCE_DIR}/harden_decoders.cmake
  DEPENDS ${GRASPFLOW_LCM_TYPES} ${CMAKE_CURRENT_SOURCE_DIR}/harden_decoders.cmake
  COMMENT "lcm-gen -x: C++ headers of graspflow_msgs, decoders hardened")
add_custom_target(graspflow_msgs_cpp DEPENDS ${headers})

set(GRASPFLOW_MSGS_JAR ${CMAKE_BINARY_DIR}/graspflow_msgs.jar CACHE INTERNAL "")
add_custom_command(
  OUTPUT ${GRASPFLOW_MSGS_JAR}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${java_dir} ${class_dir}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${java_dir} ${class_dir}
  COMMAND ${LCM_GEN} -j --jpath ${java_dir} ${GRASPFLOW_LCM_TYPES}
  COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${GRASPFLOW_LCM_JAVA_JAR} -d ${class_dir} ${java_sources}
  COMMAND ${Java_JAR_EXECUTABLE} cf ${GRASPFLOW_MSGS_JAR} -C ${class_dir} .
  DEPENDS ${GRASPFLOW_LCM_TYPES}
  COMMENT "lcm-gen -j, javac, jar: graspflow_msgs.jar for lcm-spy")
add_custom_target(graspflow_msgs_jar ALL DEPENDS ${GRASPFLOW_MSGS_JAR})

add_library(graspflow_msgs INTERFACE)
add_dependencies(graspflow_msgs graspflow_msgs_cpp)
target_include_directories(graspflow_msgs SYSTEM INTERFACE ${cpp_dir})
target_link_libraries(graspflow_msgs INTERFACE PkgConfig::LCM)
