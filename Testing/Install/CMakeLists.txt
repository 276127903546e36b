# The installed SDK: `cmake --install` of this build into a scratch prefix,
# then a project outside the tree (consumer/) found through find_package(HSS)
# is configured, built and run. Not in the sanitizer builds (the consumer
# would need their runtime flags).
if(HSS_SANITIZE OR HSS_TSAN OR NOT BUILD_SHARED_LIBS)
  return()
endif()
set(hss_install_dir "${CMAKE_BINARY_DIR}/Testing/Install")
add_test(NAME hss.install.consumer
  COMMAND "${CMAKE_COMMAND}"
    -DBUILD_DIR=${CMAKE_BINARY_DIR}
    -DWORK_DIR=${hss_install_dir}
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DGENERATOR=${CMAKE_GENERATOR}
    -P "${CMAKE_CURRENT_SOURCE_DIR}/RunConsumer.cmake")
set_tests_properties(hss.install.consumer PROPERTIES LABELS "install" TIMEOUT 900
  PASS_REGULAR_EXPRESSION "kernel: 1 contact\\(s\\).*filter: 1 contact\\(s\\).*sdk: grid 4 points 1 tet")
