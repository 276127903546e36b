if(NOT TARGET GTest::gtest_main)
  find_package(GTest REQUIRED)
endif()
add_executable(hssTetCutTest TestTetCut.cxx)
target_link_libraries(hssTetCutTest PRIVATE HSS::FiltersCutting HSS::FiltersCollision
  GTest::gtest_main)
add_test(NAME hss.cutting.TetCut COMMAND hssTetCutTest)

add_executable(hssTissueCutFilterTest TestTissueCutFilter.cxx)
target_link_libraries(hssTissueCutFilterTest PRIVATE HSS::FiltersCutting VTK::CommonCore
  VTK::CommonDataModel GTest::gtest_main)
add_test(NAME hss.cutting.TissueCutFilter COMMAND hssTissueCutFilterTest)
