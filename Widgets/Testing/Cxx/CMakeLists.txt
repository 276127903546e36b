# C++ tests of HSS::Widgets. The image tests need an X display (xvfb-run).
set(hss_widgets_tests)
vtk_add_test_cxx(hssWidgetsCxxTests hss_widgets_tests
  TestHSSContactHighlightArrays.cxx,NO_VALID)
set(hss_widgets_rendering_tests
  TestHSSContactHighlight
  TestHSSForceGauge
  TestHSSToolWidget)
if(HSS_RENDERING_TESTS)
  vtk_add_test_cxx(hssWidgetsCxxTests hss_widgets_tests
    TestHSSContactHighlight.cxx
    TestHSSForceGauge.cxx
    TestHSSToolWidget.cxx)
endif()
vtk_test_cxx_executable(hssWidgetsCxxTests hss_widgets_tests RENDERING_FACTORY
  hssWidgetsTestScene.cxx)
if(HSS_RENDERING_TESTS)
  foreach(t IN LISTS hss_widgets_rendering_tests)
    set_property(TEST "HSS::WidgetsCxx-${t}" APPEND PROPERTY LABELS rendering)
  endforeach()
endif()
