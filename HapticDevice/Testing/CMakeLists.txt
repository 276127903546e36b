# Fuzz tests: the deterministic mutation fuzzer of Testing/Fuzz/hssFuzz.h on
# every reader of outside bytes, 100k inputs each (also under ASan+UBSan).
set(hss_haptic_fuzz_tests
  HidReports:hssHidReportsFuzz
  ReportDescriptor:hssReportDescriptorFuzz
  WoodenHapticsConfig:hssWoodenHapticsConfigFuzz
  Trajectory:hssTrajectoryFuzz
  SessionCsv:hssSessionCsvFuzz)
foreach(entry IN LISTS hss_haptic_fuzz_tests)
  string(REPLACE ":" ";" entry "${entry}")
  list(GET entry 0 name)
  list(GET entry 1 t)
  add_executable(${t} ${t}.cxx)
  target_include_directories(${t} PRIVATE "${PROJECT_SOURCE_DIR}/Testing/Fuzz")
  target_link_libraries(${t} PRIVATE hssHaptic)
  target_compile_definitions(${t} PRIVATE
    HSS_FF_REPORT_DESCRIPTOR="${HSS_FF_REPORT_DESCRIPTOR}"
    HSS_UMOCKDEV_DIR="${CMAKE_CURRENT_SOURCE_DIR}/umockdev")
  add_test(NAME hss.haptic.fuzz.${name} COMMAND ${t} --iterations 100000)
  set_tests_properties(hss.haptic.fuzz.${name} PROPERTIES LABELS "haptic;fuzz" TIMEOUT 300)
endforeach()

if(NOT TARGET GTest::gtest_main)
  return()
endif()

set(hss_haptic_unit_tests
  hssHapticExchangeTest
  hssHapticLoopTest
  hssHapticParserTest
  hssHapticDeviceTest
  hssWoodenHapticsTest)
foreach(t IN LISTS hss_haptic_unit_tests)
  add_executable(${t} ${t}.cxx)
  target_link_libraries(${t} PRIVATE hssHaptic GTest::gtest_main)
  target_compile_definitions(${t} PRIVATE
    HSS_FF_REPORT_DESCRIPTOR="${HSS_FF_REPORT_DESCRIPTOR}")
  add_test(NAME ${t} COMMAND ${t})
  set_tests_properties(${t} PROPERTIES LABELS "haptic" TIMEOUT 120)
endforeach()

# The haptic server: shared memory exchange in one process and with the real
# `hss haptic-server` process.
add_executable(hssHapticShmTest hssHapticShmTest.cxx)
target_compile_definitions(hssHapticShmTest PRIVATE
  HSS_HAPTIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}/HapticDevice")
target_link_libraries(hssHapticShmTest PRIVATE hssHaptic GTest::gtest PkgConfig::JSONCPP)
add_test(NAME hssHapticShmTest COMMAND hssHapticShmTest --hss $<TARGET_FILE:hss>)
set_tests_properties(hssHapticShmTest PROPERTIES LABELS "haptic" TIMEOUT 300)
# Tests that run threads: scripts/test.sh runs them again under ThreadSanitizer.
set_property(TEST hssHapticExchangeTest hssHapticLoopTest hssHapticShmTest
  APPEND PROPERTY LABELS threads)

# End-to-end driver tests against umockdev-emulated hidraw devices.
pkg_check_modules(UMOCKDEV IMPORTED_TARGET umockdev-1.0)
if(TARGET PkgConfig::UMOCKDEV AND TARGET PkgConfig::HIDAPI AND TARGET GTest::gtest)
  add_executable(hssHapticUmockdevTest hssHapticUmockdevTest.cxx)
  target_link_libraries(hssHapticUmockdevTest PRIVATE hssHaptic PkgConfig::UMOCKDEV GTest::gtest
    PkgConfig::JSONCPP)
  target_compile_definitions(hssHapticUmockdevTest PRIVATE
    HSS_FF_REPORT_DESCRIPTOR="${HSS_FF_REPORT_DESCRIPTOR}"
    HSS_UMOCKDEV_DIR="${CMAKE_CURRENT_SOURCE_DIR}/umockdev")
  if(HSS_SANITIZE)
    # The client runs under LD_PRELOAD; ASan insists on being first in it.
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
      OUTPUT_VARIABLE hss_asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
    get_filename_component(hss_asan_runtime "${hss_asan_runtime}" REALPATH)
    target_compile_definitions(hssHapticUmockdevTest PRIVATE HSS_ASAN_RUNTIME="${hss_asan_runtime}")
  endif()
  add_test(NAME hssHapticUmockdevTest COMMAND hssHapticUmockdevTest --hss $<TARGET_FILE:hss>)
  set_tests_properties(hssHapticUmockdevTest PROPERTIES LABELS "haptic;umockdev" TIMEOUT 120)
endif()
