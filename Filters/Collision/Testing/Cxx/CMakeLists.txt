vtk_add_test_cxx(hssFiltersCollisionCxxTests tests NO_DATA NO_VALID NO_OUTPUT
                   TestHSSCollisionKernel.cxx TestHSSCollisionDetectionFilter.cxx)
  vtk_test_cxx_executable(hssFiltersCollisionCxxTests tests)
    target_link_libraries(hssFiltersCollisionCxxTests PRIVATE glm::glm)
