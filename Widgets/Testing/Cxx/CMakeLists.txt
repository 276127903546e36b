# C++ tests of HSS::Widgets. The image tests need an X display (xvfb-run):
# they compare the window with Widgets/Testing/Data/Baseline/<test>.png.
if(NOT TARGET GTest::gtest_main)
  find_package(GTest REQUIRED)
endif()
set(hss_widgets_sources TestHSSContactHighlightArrays.cxx hssWidgetsTestScene.cxx)
if(HSS_RENDERING_TESTS)
  list(APPEND hss_widgets_sources
    TestHSSContactHighlight.cxx
    TestHSSForceGauge.cxx
    TestHSSToolWidget.cxx)
endif()
add_executable(hssWidgetsTest ${hss_widgets_sources})
target_compile_definitions(hssWidgetsTest PRIVATE
  HSS_WIDGETS_BASELINE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../Data/Baseline"
  HSS_WIDGETS_TEMP_DIR="${CMAKE_BINARY_DIR}/Testing/Temporary")
target_link_libraries(hssWidgetsTest PRIVATE HSS::Widgets VTK::CommonCore VTK::CommonDataModel
  VTK::CommonExecutionModel VTK::FiltersCore VTK::FiltersGeometry VTK::FiltersGeneral
  VTK::FiltersSources VTK::ImagingCore VTK::InteractionStyle VTK::RenderingCore
  VTK::RenderingFreeType VTK::RenderingOpenGL2 VTK::TestingCore VTK::TestingRendering
  GTest::gtest_main)
vtk_module_autoinit(TARGETS hssWidgetsTest
  MODULES
    HSS::Widgets
    VTK::InteractionStyle
    VTK::RenderingFreeType
    VTK::RenderingOpenGL2)
file(MAKE_DIRECTORY "${CMAKE_BINARY_DIR}/Testing/Temporary")
add_test(NAME hss.widgets.ContactHighlightArrays
  COMMAND hssWidgetsTest --gtest_filter=ContactHighlight.Arrays)
if(HSS_RENDERING_TESTS)
  foreach(t IN ITEMS ContactHighlight.RegressionImage ForceGauge.RegressionImage
      ToolWidget.DragWheelWorkspaceAndImage)
    string(REGEX REPLACE "\\..*" "" suite "${t}")
    add_test(NAME hss.widgets.${suite} COMMAND hssWidgetsTest --gtest_filter=${t})
    set_tests_properties(hss.widgets.${suite} PROPERTIES LABELS rendering)
  endforeach()
endif()
