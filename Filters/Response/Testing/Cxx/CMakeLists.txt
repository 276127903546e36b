# Kernel tests (GTest): the force map, backtracking, deformation responses.
if(NOT TARGET GTest::gtest_main)
  find_package(GTest REQUIRED)
endif()
add_executable(hssForceMapTest TestForceMap.cxx)
target_link_libraries(hssForceMapTest PRIVATE hssForceMap HSS::FiltersResponse VTK::CommonCore
  VTK::TestingCore GTest::gtest_main)
add_test(NAME hss.response.ForceMap COMMAND hssForceMapTest)
