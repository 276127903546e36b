if(NOT TARGET GTest::gtest_main)
  find_package(GTest REQUIRED)
endif()
add_executable(hssTetModelTest TestTetModel.cxx)
target_include_directories(hssTetModelTest PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(hssTetModelTest PRIVATE HSS::FiltersDeformation VTK::CommonCore
  VTK::CommonDataModel VTK::TestingCore GTest::gtest_main)
add_test(NAME hss.deformation.TetModel COMMAND hssTetModelTest)

add_executable(hssFemTest TestFemElement.cxx TestFemValidation.cxx)
target_link_libraries(hssFemTest PRIVATE HSS::FiltersDeformation GTest::gtest_main)
add_test(NAME hss.deformation.FemElement COMMAND hssFemTest --gtest_filter=FemElement.*:FemModel.*)
add_test(NAME hss.deformation.FemValidation COMMAND hssFemTest --gtest_filter=FemValidation.*)

add_executable(hssXpbdParallelTest TestXpbdParallel.cxx)
target_include_directories(hssXpbdParallelTest PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(hssXpbdParallelTest PRIVATE HSS::FiltersDeformation GTest::gtest_main)
add_test(NAME hss.deformation.XpbdParallel COMMAND hssXpbdParallelTest)
# The sweep's second thread is its own (SweepPartner), so the TSan pass
# checks the two parts for real.
set_tests_properties(hss.deformation.XpbdParallel PROPERTIES LABELS "threads")

add_executable(hssXpbdFemBatchTest TestXpbdFemBatch.cxx)
target_include_directories(hssXpbdFemBatchTest PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(hssXpbdFemBatchTest PRIVATE HSS::FiltersDeformation GTest::gtest_main)
add_test(NAME hss.deformation.XpbdFemBatch COMMAND hssXpbdFemBatchTest)
