if(NOT TARGET GTest::gtest_main)
  find_package(GTest REQUIRED)
endif()
add_executable(hssTetModelTest TestTetModel.cxx)
target_include_directories(hssTetModelTest PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(hssTetModelTest PRIVATE HSS::FiltersDeformation VTK::CommonCore
  VTK::CommonDataModel VTK::TestingCore GTest::gtest_main)
add_test(NAME hss.deformation.TetModel COMMAND hssTetModelTest)
