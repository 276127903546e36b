if(NOT TARGET GTest::gtest_main)
  find_package(GTest REQUIRED)
endif()
# The kernel against brute force (hss::collision::Detector) and the VTK filter.
add_executable(hssCollisionTest TestHSSCollisionKernel.cxx TestHSSCollisionDetectionFilter.cxx)
target_link_libraries(hssCollisionTest PRIVATE HSS::FiltersCollision VTK::CommonCore
  VTK::CommonDataModel VTK::CommonExecutionModel VTK::TestingCore glm::glm GTest::gtest_main)
add_test(NAME hss.collision.Kernel COMMAND hssCollisionTest --gtest_filter=CollisionKernel.*)
add_test(NAME hss.collision.DetectionFilter
  COMMAND hssCollisionTest --gtest_filter=CollisionDetectionFilter.*)
