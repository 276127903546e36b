# A project outside the tree that uses the installed SDK (Testing/Install).
cmake_minimum_required(VERSION 3.16)
project(HSSConsumer CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(HSS REQUIRED)
add_executable(consumer consumer.cxx)
target_link_libraries(consumer PRIVATE HSS::FiltersResponse HSS::FiltersCollision HSS::FiltersCore
  HSS::hssForceMap HSS::hssCommon)
