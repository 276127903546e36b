# Integration tests of the meshes `hss data` makes (fixture HSSData).
if(NOT TARGET hssData)
  return()
endif()

if(TARGET GTest::gtest_main)
  add_executable(hssDataTest hssDataTest.cxx)
  target_link_libraries(hssDataTest PRIVATE hssData HSS::FiltersMeshing GTest::gtest_main
    VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::jsoncpp)
  set(hss_data_env
    "HSS_TEST_DATA_DIR=${HSS_TEST_DATA_DIR}"
    "HSS_TEST_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work")
  foreach(t IN ITEMS
      manifest:Manifest.*
      files:Files.*
      cache:Generate.CacheReusesAndRepairs
      determinism:Generate.DeterministicFromScratch
      errors:Generate.BadInputIsAnError
      refine:Surface.*)
    string(REPLACE ":" ";" parts "${t}")
    list(GET parts 0 name)
    list(GET parts 1 filter)
    add_test(NAME hss.data.${name} COMMAND hssDataTest --gtest_filter=${filter})
    set_tests_properties(hss.data.${name} PROPERTIES
      ENVIRONMENT "${hss_data_env}"
      FIXTURES_REQUIRED HSSData
      TIMEOUT 600)
  endforeach()
endif()

if(HSS_WRAP_PYTHON)
  add_test(NAME hss.data.python.check
    COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/check_meshes.py"
      "${HSS_TEST_DATA_DIR}" "$<TARGET_FILE:hss>")
  set_tests_properties(hss.data.python.check PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/lib/python3/dist-packages"
    FIXTURES_REQUIRED HSSData
    LABELS python
    TIMEOUT 600)
endif()
