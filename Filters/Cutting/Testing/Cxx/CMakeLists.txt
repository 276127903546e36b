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

add_executable(hssCutTissueModelTest TestCutTissueModel.cxx)
target_link_libraries(hssCutTissueModelTest PRIVATE HSS::FiltersCutting HSS::FiltersDeformation
  GTest::gtest_main)
add_test(NAME hss.cutting.TissueModel COMMAND hssCutTissueModelTest)

# Fuzz test of the blade path reader (Testing/Fuzz/hssFuzz.h), 100k inputs.
add_executable(hssBladeCsvFuzz hssBladeCsvFuzz.cxx)
target_include_directories(hssBladeCsvFuzz PRIVATE "${PROJECT_SOURCE_DIR}/Testing/Fuzz")
target_link_libraries(hssBladeCsvFuzz PRIVATE HSS::FiltersCutting)
add_test(NAME hss.cutting.fuzz.BladeCsv COMMAND hssBladeCsvFuzz --iterations 100000)
set_tests_properties(hss.cutting.fuzz.BladeCsv PROPERTIES LABELS "fuzz" TIMEOUT 300)
