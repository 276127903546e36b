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

# The scripted excision, headless, against facts computed without the app
# (needs X: run under xvfb-run, like the app's other rendering tests).
if(TARGET hss-app AND TARGET hss AND HSS_RENDERING_TESTS)
  add_test(NAME hss.laparoscopy.excision_demo
    COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/check_excision_demo.py"
            "$<TARGET_FILE:hss-app>" "$<TARGET_FILE:hss>" "${HSS_TEST_DATA_DIR}"
            "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/excision"
            "${PROJECT_SOURCE_DIR}/Testing/Data/Baseline/hssAppExcisionLifted.png")
  # COST: the longest tests start first under ctest -j (not last, in a tail).
  set_tests_properties(hss.laparoscopy.excision_demo PROPERTIES
    LABELS "rendering;python" FIXTURES_REQUIRED HSSData TIMEOUT 900 COST 300)
  # The same excision half-way through the incision (9 s), the organs seen
  # through: the cut faces along the edge's path, and the regression image.
  add_test(NAME hss.laparoscopy.excision_halfway
    COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/check_excision_halfway.py"
            "$<TARGET_FILE:hss-app>" "${HSS_TEST_DATA_DIR}" "${PROJECT_SOURCE_DIR}"
            "${CMAKE_CURRENT_BINARY_DIR}/excision-halfway"
            "${PROJECT_SOURCE_DIR}/Testing/Data/Baseline/hssAppExcisionHalfway.png")
  set_tests_properties(hss.laparoscopy.excision_halfway PROPERTIES
    LABELS "rendering;python" FIXTURES_REQUIRED HSSData TIMEOUT 600 COST 200)
  # A session script on the wall clock: the physics thread takes the
  # instrument from the script while the GUI thread renders and scores
  # (labelled threads: scripts/test.sh runs it under ThreadSanitizer).
  add_test(NAME hss.laparoscopy.threads.session_script
    COMMAND hss-app --headless --realtime --scene "${PROJECT_SOURCE_DIR}/Data/scenes/palpation.json"
            --data "${HSS_TEST_DATA_DIR}" --script "${PROJECT_SOURCE_DIR}/Data/scenes/excision-demo.csv"
            --seconds 3 --score-json "${CMAKE_CURRENT_BINARY_DIR}/threads-score.json")
  set_tests_properties(hss.laparoscopy.threads.session_script PROPERTIES
    LABELS "rendering;threads" FIXTURES_REQUIRED HSSData TIMEOUT 600 RESOURCE_LOCK hss_realtime_cpu
    PASS_REGULAR_EXPRESSION "score \\(palpation\\)")
  # Depth cue: the instrument's shadow (--shadows on) darkens the tissue
  # under it as seen from the light, and nothing else (a shadow-map pass
  # under the software GL of Xvfb).
  add_test(NAME hss.laparoscopy.shadows
    COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/check_shadows.py"
            "$<TARGET_FILE:hss-app>" "${HSS_TEST_DATA_DIR}"
            "${PROJECT_SOURCE_DIR}/Data/scenes/palpation.json" "${CMAKE_CURRENT_BINARY_DIR}/shadows")
  set_tests_properties(hss.laparoscopy.shadows PROPERTIES
    LABELS "rendering;python" FIXTURES_REQUIRED HSSData TIMEOUT 300)
  # Figure 7: the three deformation responses side by side in one image,
  # each pressing the tumour (contacts at the end) within the device limit.
  add_test(NAME hss.laparoscopy.figure7
    COMMAND hss-app --headless --scene "${PROJECT_SOURCE_DIR}/Data/scenes/figure7.json"
            --data "${HSS_TEST_DATA_DIR}" --size 1200x400
            --screenshot "${CMAKE_CURRENT_BINARY_DIR}/figure7.png")
  set_tests_properties(hss.laparoscopy.figure7 PROPERTIES LABELS rendering
    FIXTURES_REQUIRED HSSData TIMEOUT 300
    PASS_REGULAR_EXPRESSION "figure7 penalty: contacts at the end [1-9][0-9]*.*figure7 contact: contacts at the end [1-9][0-9]*.*figure7 spring: contacts at the end [1-9][0-9]*.*screenshot")
endif()

add_executable(hssScenesTest hssScenesTest.cxx)
target_compile_definitions(hssScenesTest PRIVATE HSS_SCENES_DIR="${PROJECT_SOURCE_DIR}/Data/scenes")
target_link_libraries(hssScenesTest PRIVATE HSS::FiltersResponse GTest::gtest_main)
add_test(NAME hss.laparoscopy.Scenes COMMAND hssScenesTest)
set_tests_properties(hss.laparoscopy.Scenes PROPERTIES FIXTURES_REQUIRED HSSData
  ENVIRONMENT "HSS_TEST_DATA_DIR=${HSS_TEST_DATA_DIR}")
