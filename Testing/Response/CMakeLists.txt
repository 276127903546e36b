# hss simulate (and hss bench response) on the generated training scene.
if(NOT TARGET hss OR NOT TARGET HSS::FiltersResponse)
  return()
endif()
# Sanitizer builds run 5-10x slower: fewer stiffness values there.
set(hss_simulate_light)
if(HSS_SANITIZE)
  set(hss_simulate_light --light)
endif()
foreach(mode options sweep out preset substep)
  add_test(NAME hss.simulate.${mode}
    COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/test_simulate.py" ${mode}
            --hss "$<TARGET_FILE:hss>" --data "${HSS_TEST_DATA_DIR}"
            --work "${CMAKE_CURRENT_BINARY_DIR}/simulate-${mode}" ${hss_simulate_light})
  set_tests_properties(hss.simulate.${mode} PROPERTIES FIXTURES_REQUIRED HSSData TIMEOUT 600)
endforeach()

# A scene of the test's own (block, probe, trajectory named by path): tool.csv.
add_test(NAME hss.simulate.own_scene
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/test_simulate_own_scene.py"
          --hss "$<TARGET_FILE:hss>" --work "${CMAKE_CURRENT_BINARY_DIR}/simulate-own-scene")
set_tests_properties(hss.simulate.own_scene PROPERTIES TIMEOUT 300)

# Numbers in settings: the whole value (hss::ParseFiniteNumber), no blank around it.
if(TARGET GTest::gtest_main)
  add_executable(hssSettingNumbersTest TestSettingNumbers.cxx)
  target_link_libraries(hssSettingNumbersTest PRIVATE HSS::FiltersResponse GTest::gtest_main)
  add_test(NAME hss.response.SettingNumbers COMMAND hssSettingNumbersTest)
endif()

add_test(NAME hss.bench.response.quick
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/test_bench_response.py"
          --hss "$<TARGET_FILE:hss>" --data "${HSS_TEST_DATA_DIR}" --out "${CMAKE_CURRENT_BINARY_DIR}/bench")
# COST: the longest tests start first under ctest -j (not last, in a tail).
set_tests_properties(hss.bench.response.quick PROPERTIES FIXTURES_REQUIRED HSSData TIMEOUT 900
  LABELS "benchmark" COST 400)

# vtkHSSCollisionDetection -> vtkHSSCollisionResponse on the data meshes (C++ and Python).
if(TARGET GTest::gtest_main AND TARGET HSS::FiltersCollision)
  add_executable(hssResponsePipelineTest TestResponsePipeline.cxx)
  target_link_libraries(hssResponsePipelineTest PRIVATE HSS::FiltersResponse HSS::FiltersCollision
    VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::IOXML VTK::TestingCore
    GTest::gtest_main)
  add_test(NAME hss.response.Pipeline COMMAND hssResponsePipelineTest)
  set_tests_properties(hss.response.Pipeline PROPERTIES
    ENVIRONMENT "HSS_TEST_DATA_DIR=${HSS_TEST_DATA_DIR}" FIXTURES_REQUIRED HSSData TIMEOUT 300)
endif()
if(HSS_WRAP_PYTHON)
  add_test(NAME hss.response.PipelinePython
    COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/test_response_pipeline.py"
            --data "${HSS_TEST_DATA_DIR}")
  set_tests_properties(hss.response.PipelinePython PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/lib/python3/dist-packages"
    FIXTURES_REQUIRED HSSData LABELS python TIMEOUT 300)
endif()
