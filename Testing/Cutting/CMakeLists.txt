# Cutting in the simulation; hss cut and hss bench cutting on the generated meshes.
if(NOT TARGET HSS::FiltersCutting OR NOT TARGET HSS::FiltersResponse)
  return()
endif()
if(NOT TARGET GTest::gtest_main)
  find_package(GTest REQUIRED)
endif()
add_executable(hssSimulationCutTest TestSimulationCut.cxx)
target_include_directories(hssSimulationCutTest PRIVATE
  "${PROJECT_SOURCE_DIR}/Filters/Cutting/Testing/Cxx")
target_link_libraries(hssSimulationCutTest PRIVATE HSS::FiltersResponse HSS::FiltersCutting
  HSS::FiltersCollision GTest::gtest_main)
add_test(NAME hss.cutting.Simulation COMMAND hssSimulationCutTest)

add_executable(hssTopologyEditsTest TestTopologyEdits.cxx)
target_include_directories(hssTopologyEditsTest PRIVATE
  "${PROJECT_SOURCE_DIR}/Filters/Cutting/Testing/Cxx")
target_link_libraries(hssTopologyEditsTest PRIVATE HSS::FiltersResponse HSS::FiltersCutting
  GTest::gtest_main)
add_test(NAME hss.cutting.TopologyEdits COMMAND hssTopologyEditsTest)

if(NOT TARGET hss)
  return()
endif()
add_test(NAME hss.cut.cli
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/test_cut_cli.py"
          --hss "$<TARGET_FILE:hss>" --data "${HSS_TEST_DATA_DIR}" --work "${CMAKE_CURRENT_BINARY_DIR}/cut")
set_tests_properties(hss.cut.cli PROPERTIES FIXTURES_REQUIRED HSSData TIMEOUT 300 LABELS "python")

add_test(NAME hss.bench.cutting.quick
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/test_cut_cli.py" --bench
          --hss "$<TARGET_FILE:hss>" --data "${HSS_TEST_DATA_DIR}" --work "${CMAKE_CURRENT_BINARY_DIR}/bench")
set_tests_properties(hss.bench.cutting.quick PROPERTIES FIXTURES_REQUIRED HSSData TIMEOUT 600
  LABELS "benchmark;python")

foreach(cmd "cut" "bench;cutting")
  string(REPLACE ";" "." name "${cmd}")
  add_test(NAME hss.cli.help.${name} COMMAND hss ${cmd} --help)
  set_tests_properties(hss.cli.help.${name} PROPERTIES PASS_REGULAR_EXPRESSION "^usage: hss ")
endforeach()

if(HSS_WRAP_PYTHON)
  add_test(NAME hss.cutting.python
    COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/test_cut_python.py" --data "${HSS_TEST_DATA_DIR}")
  set_tests_properties(hss.cutting.python PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/lib/python3/dist-packages"
    FIXTURES_REQUIRED HSSData LABELS python TIMEOUT 300)
endif()
