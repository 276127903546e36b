# Tests of hss-app: its training metrics, and the app itself on the default
# scene under a scripted push (screenshots against baselines, force log
# inside the device limit). The rendering tests need X: run under xvfb-run.
if(NOT TARGET hss-app)
  return()
endif()
set(hss_app_baselines "${PROJECT_SOURCE_DIR}/Testing/Data/Baseline")
set(hss_app_out "${CMAKE_CURRENT_BINARY_DIR}")

# The session script reader (hss-app --script / --record): unit test, and
# its fuzz test (Testing/Fuzz/hssFuzz.h), 100k inputs.
add_executable(hssSessionScriptFuzz hssSessionScriptFuzz.cxx)
target_include_directories(hssSessionScriptFuzz PRIVATE "${PROJECT_SOURCE_DIR}/Testing/Fuzz")
target_link_libraries(hssSessionScriptFuzz PRIVATE hssAppCore)
add_test(NAME hss.app.fuzz.SessionScript COMMAND hssSessionScriptFuzz --iterations 100000)
set_tests_properties(hss.app.fuzz.SessionScript PROPERTIES LABELS "fuzz" TIMEOUT 300)

if(GTest_FOUND)
  add_executable(hssSessionScriptTest hssSessionScriptTest.cxx)
  target_link_libraries(hssSessionScriptTest PRIVATE hssAppCore GTest::gtest_main)
  add_test(NAME hss.app.SessionScript COMMAND hssSessionScriptTest)
  add_executable(hssTrainingMetricsTest hssTrainingMetricsTest.cxx)
  target_link_libraries(hssTrainingMetricsTest PRIVATE hssAppCore GTest::gtest_main)
  add_test(NAME hss.app.metrics COMMAND hssTrainingMetricsTest)
  add_executable(hssTrainingSessionTest hssTrainingSessionTest.cxx)
  target_link_libraries(hssTrainingSessionTest PRIVATE hssAppCore GTest::gtest_main
    VTK::InteractionStyle VTK::RenderingFreeType VTK::RenderingOpenGL2)
  target_compile_definitions(hssTrainingSessionTest PRIVATE
    HSS_SCENES_DIR="${PROJECT_SOURCE_DIR}/Data/scenes")
  add_test(NAME hss.app.session COMMAND hssTrainingSessionTest)
  set_tests_properties(hss.app.session PROPERTIES FIXTURES_REQUIRED HSSData
    ENVIRONMENT "HSS_TEST_DATA_DIR=${HSS_TEST_DATA_DIR}")
endif()

# Bad input is refused with a message naming it (no X needed: it fails first).
add_test(NAME hss.app.bad_option
  COMMAND hss-app --headless --frames 1 --data "${HSS_TEST_DATA_DIR}"
          --set response.deformation=bogus)
set_tests_properties(hss.app.bad_option PROPERTIES
  PASS_REGULAR_EXPRESSION "response.deformation" FIXTURES_REQUIRED HSSData)
add_test(NAME hss.app.bad_argument COMMAND hss-app --headless --frames zero)
set_tests_properties(hss.app.bad_argument PROPERTIES
  PASS_REGULAR_EXPRESSION "--frames needs a whole number")
foreach(bad "shadows;maybe;--shadows needs on or off"
            "camera-orbit;30;--camera-orbit needs AZIMUTH,ELEVATION"
            "camera-orbit;10,95;--camera-orbit needs AZIMUTH,ELEVATION"
            "tissue-opacity;0;--tissue-opacity needs a number in")
  list(GET bad 0 option)
  list(GET bad 1 value)
  list(GET bad 2 message)
  string(MAKE_C_IDENTIFIER "${option}_${value}" name)
  add_test(NAME hss.app.bad_argument.${name} COMMAND hss-app --headless --${option} ${value})
  set_tests_properties(hss.app.bad_argument.${name} PROPERTIES
    PASS_REGULAR_EXPRESSION "${message}")
endforeach()

if(NOT HSS_RENDERING_TESTS)
  return()
endif()

# The default scene (the clinical preset), scripted session, screenshot and force log.
add_test(NAME hss.app.training
  COMMAND hss-app --headless --data "${HSS_TEST_DATA_DIR}"
          --screenshot "${hss_app_out}/training.png" --force-log "${hss_app_out}/training-force.csv"
          --metrics "${hss_app_out}/training-metrics.csv"
          --compare "${hss_app_baselines}/hssAppTraining.png")
set(hss_app_tests hss.app.training)

# The paper's Figure 7 a-c: the same push with each deformation response.
foreach(d penalty contact spring)
  add_test(NAME hss.app.figure7.${d}
    COMMAND hss-app --headless --data "${HSS_TEST_DATA_DIR}" --set response.deformation=${d}
            --screenshot "${hss_app_out}/figure7-${d}.png"
            --force-log "${hss_app_out}/figure7-${d}-force.csv"
            --compare "${hss_app_baselines}/hssAppFigure7_${d}.png")
  list(APPEND hss_app_tests hss.app.figure7.${d})
endforeach()

# The "not built:" lines name what this build lacks: hidapi (hardware
# devices, the SpaceMouse) exactly when CMake found no hidapi.
add_test(NAME hss.app.missing_parts
  COMMAND hss-app --headless --frames 1 --data "${HSS_TEST_DATA_DIR}")
if(TARGET PkgConfig::HIDAPI)
  set_tests_properties(hss.app.missing_parts PROPERTIES
    FAIL_REGULAR_EXPRESSION "not built" PASS_REGULAR_EXPRESSION "contacts at the end")
else()
  set_tests_properties(hss.app.missing_parts PROPERTIES
    PASS_REGULAR_EXPRESSION "not built: hidapi")
endif()
list(APPEND hss_app_tests hss.app.missing_parts)

# A scene without a device: no haptic thread, no force.
add_test(NAME hss.app.no_device
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/check_no_device.py"
          "$<TARGET_FILE:hss-app>" "${HSS_TEST_DATA_DIR}" "${hss_app_out}/no-device-force.csv")
list(APPEND hss_app_tests hss.app.no_device)

# Without DISPLAY the app runs itself again under xvfb-run (its own X server:
# see hss_own_xserver in Testing/ParaView).
add_test(NAME hss.app.no_display
  COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY --unset=HSS_APP_XVFB
          $<TARGET_FILE:hss-app> --headless --frames 3 --data "${HSS_TEST_DATA_DIR}"
          --screenshot "${hss_app_out}/no-display.png")
set_tests_properties(hss.app.no_display PROPERTIES
  PASS_REGULAR_EXPRESSION "screenshot .*no-display.png" RESOURCE_LOCK hss_own_xserver)
list(APPEND hss_app_tests hss.app.no_display)

# The window itself: starts, loads the default scene, runs its timer with the
# haptic loop on its thread, saves the 3D view and quits.
add_test(NAME hss.app.window
  COMMAND hss-app --no-hardware --data "${HSS_TEST_DATA_DIR}" --quit-after 20
          --screenshot "${hss_app_out}/window.png")
set_tests_properties(hss.app.window PROPERTIES
  PASS_REGULAR_EXPRESSION "window ran 20 frames")
list(APPEND hss_app_tests hss.app.window)

# The window on figure7.json: the three deformation responses side by side,
# each panel labelled and stepping its own session.
add_test(NAME hss.app.window_figure7
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/check_figure7_window.py"
          "$<TARGET_FILE:hss-app>" "${HSS_TEST_DATA_DIR}"
          "${PROJECT_SOURCE_DIR}/Data/scenes/figure7.json" "${hss_app_out}/window-figure7.png")
list(APPEND hss_app_tests hss.app.window_figure7)

# --record in the window writes a session script the headless app replays.
add_test(NAME hss.app.record
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/check_record.py" "$<TARGET_FILE:hss-app>"
          "${HSS_TEST_DATA_DIR}" "${PROJECT_SOURCE_DIR}/Data/scenes/palpation.json"
          "${hss_app_out}/record")
list(APPEND hss_app_tests hss.app.record)

set_tests_properties(${hss_app_tests} PROPERTIES
  LABELS rendering FIXTURES_REQUIRED HSSData TIMEOUT 300)

# The app's threads (physics, haptics, rendering from snapshots, the haptic
# server link): Testing/App/check_threads.py.
set(hss_threads_slow)
if(HSS_TSAN OR HSS_SANITIZE)
  set(hss_threads_slow --slow)
endif()
foreach(mode gui_stall realtime overrun failure no_shm server)
  add_test(NAME hss.app.threads.${mode}
    COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/check_threads.py" ${mode}
            --app "$<TARGET_FILE:hss-app>" --hss "$<TARGET_FILE:hss>" --data "${HSS_TEST_DATA_DIR}"
            --work "${hss_app_out}/threads-${mode}" ${hss_threads_slow})
  set_tests_properties(hss.app.threads.${mode} PROPERTIES
    LABELS "rendering;threads" FIXTURES_REQUIRED HSSData TIMEOUT 600)
endforeach()
# The wall-clock runs pin their physics thread to the same CPU: one at a time.
set_tests_properties(hss.app.threads.realtime hss.app.threads.overrun hss.app.threads.server
  PROPERTIES RESOURCE_LOCK hss_realtime_cpu)

add_test(NAME hss.bench.realtime.quick
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/check_bench_realtime.py"
          "$<TARGET_FILE:hss>" "${HSS_TEST_DATA_DIR}" "${hss_app_out}/bench-realtime.json")
set_tests_properties(hss.bench.realtime.quick PROPERTIES
  LABELS "benchmark;rendering" FIXTURES_REQUIRED HSSData TIMEOUT 300 RUN_SERIAL ON)
