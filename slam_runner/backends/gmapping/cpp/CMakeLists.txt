# mogaslam-gmapping-bridge: openslam_gmapping's GridSlamProcessor behind a framed stdin/stdout protocol.
# Built by `mogaslam gmapping install`: GMAPPING_SOURCE is the extracted openslam_gmapping tree, whose libraries
# (utils, sensor, scanmatcher, gridfastslam) are compiled here directly, without catkin, ROS or its GUI.
cmake_minimum_required(VERSION 3.16)
project(mogaslam_gmapping_bridge CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
if(NOT GMAPPING_SOURCE)
  message(FATAL_ERROR "set -DGMAPPING_SOURCE=<the extracted openslam_gmapping tree>")
endif()
# catkin generated one export header per library; a static build needs them empty.
set(EXPORTS ${CMAKE_BINARY_DIR}/exports)
foreach(part utils sensor/sensor_base sensor/sensor_odometry sensor/sensor_range log configfile scanmatcher
        gridfastslam)
  get_filename_component(name ${part} NAME)
  string(TOUPPER ${name} macro)
  file(WRITE ${EXPORTS}/gmapping/${part}/${name}_export.h "#pragma once\n#define ${macro}_EXPORT\n")
endforeach()
set(G ${GMAPPING_SOURCE})
add_library(gmapping STATIC
  ${G}/utils/stat.cpp ${G}/utils/movement.cpp
  ${G}/sensor/sensor_base/sensor.cpp ${G}/sensor/sensor_base/sensorreading.cpp
  ${G}/sensor/sensor_odometry/odometrysensor.cpp ${G}/sensor/sensor_odometry/odometryreading.cpp
  ${G}/sensor/sensor_range/rangesensor.cpp ${G}/sensor/sensor_range/rangereading.cpp
  ${G}/scanmatcher/smmap.cpp ${G}/scanmatcher/scanmatcher.cpp ${G}/scanmatcher/eig3.cpp
  ${G}/gridfastslam/gridslamprocessor_tree.cpp ${G}/gridfastslam/motionmodel.cpp
  ${G}/gridfastslam/gridslamprocessor.cpp)
target_include_directories(gmapping PUBLIC ${G}/include ${EXPORTS})
target_compile_options(gmapping PRIVATE -w)  # the vendored code as it is; its warnings are not ours to fix
add_executable(mogaslam-gmapping-bridge main.cpp)
target_include_directories(mogaslam-gmapping-bridge PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../cpp)
target_link_libraries(mogaslam-gmapping-bridge gmapping)
install(TARGETS mogaslam-gmapping-bridge RUNTIME DESTINATION bin)
