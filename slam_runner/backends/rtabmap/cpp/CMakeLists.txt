# mogaslam-rtabmap-bridge: runs rtabmap::Rtabmap on frames a Python process sends over stdin/stdout.
# Built by `mogaslam rtabmap install` against the RTAB-Map it installed (find_package(RTABMap)).
cmake_minimum_required(VERSION 3.16)
# C as well as CXX: PCL pulls in VTK's CMake config, whose VTK::mpi target needs MPI::MPI_C (FindMPI needs C).
project(mogaslam_rtabmap_bridge C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(RTABMap REQUIRED)
add_executable(mogaslam-rtabmap-bridge main.cpp)
target_include_directories(mogaslam-rtabmap-bridge PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../cpp)
target_link_libraries(mogaslam-rtabmap-bridge rtabmap::core)
install(TARGETS mogaslam-rtabmap-bridge RUNTIME DESTINATION bin)
