if(NOT TARGET GTest::gtest_main)
  return()
endif()

set(hss_haptic_unit_tests
  hssHapticExchangeTest
  hssHapticLoopTest
  hssHapticParserTest
  hssHapticDeviceTest)
foreach(t IN LISTS hss_haptic_unit_tests)
  add_executable(${t} ${t}.cxx)
  target_link_libraries(${t} PRIVATE hssHaptic GTest::gtest_main)
  target_compile_definitions(${t} PRIVATE
    HSS_FF_REPORT_DESCRIPTOR="${HSS_FF_REPORT_DESCRIPTOR}")
  add_test(NAME ${t} COMMAND ${t})
  set_tests_properties(${t} PROPERTIES LABELS "haptic" TIMEOUT 120)
endforeach()
