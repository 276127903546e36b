# Laparoscopy kernels (issue 19): ports and the fulcrum.
if(NOT TARGET HSS::FiltersResponse)
  return()
endif()
if(NOT TARGET GTest::gtest_main)
  find_package(GTest REQUIRED)
endif()
add_executable(hssPortTest hssPortTest.cxx)
target_link_libraries(hssPortTest PRIVATE HSS::FiltersResponse GTest::gtest_main)
add_test(NAME hss.laparoscopy.Port COMMAND hssPortTest)

add_executable(hssSimulationInstrumentTest hssSimulationInstrumentTest.cxx)
target_include_directories(hssSimulationInstrumentTest PRIVATE
  "${PROJECT_SOURCE_DIR}/Filters/Cutting/Testing/Cxx")
target_link_libraries(hssSimulationInstrumentTest PRIVATE HSS::FiltersResponse
  HSS::FiltersCollision GTest::gtest_main)
add_test(NAME hss.laparoscopy.SimulationInstrument COMMAND hssSimulationInstrumentTest)

add_executable(hssExcisionScoreTest hssExcisionScoreTest.cxx)
target_include_directories(hssExcisionScoreTest PRIVATE
  "${PROJECT_SOURCE_DIR}/Filters/Cutting/Testing/Cxx")
target_link_libraries(hssExcisionScoreTest PRIVATE HSS::FiltersResponse GTest::gtest_main)
add_test(NAME hss.laparoscopy.ExcisionScore COMMAND hssExcisionScoreTest)
