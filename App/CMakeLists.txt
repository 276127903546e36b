add_subdirectory(cli)
if(HSS_BUILD_APP AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/qt/CMakeLists.txt")
  add_subdirectory(qt)
endif()
