# HSS haptic device layer: devices, the haptic loop, hidapi drivers.
# No VTK, no Qt.
set(hss_haptic_sources
  hssHapticDevice.cxx
  hssHapticLoop.cxx
  hssHapticBench.cxx
  hssHapticShm.cxx
  hssHapticReconnect.cxx
  hssHidReports.cxx
  hssSessionRecorder.cxx
  hssWoodenHaptics.cxx)
if(TARGET PkgConfig::HIDAPI)
  list(APPEND hss_haptic_sources hssHidDevice.cxx)
endif()
add_library(hssHaptic ${hss_haptic_sources})
target_include_directories(hssHaptic PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_features(hssHaptic PUBLIC cxx_std_17)
target_link_libraries(hssHaptic PUBLIC Threads::Threads hssCommon)
# The WoodenHaptics configuration file (JSON): Debian's libjsoncpp-dev, the
# same library VTK's jsoncpp module uses.
pkg_check_modules(JSONCPP REQUIRED IMPORTED_TARGET jsoncpp)
target_link_libraries(hssHaptic PRIVATE PkgConfig::JSONCPP)
if(TARGET PkgConfig::HIDAPI)
  target_link_libraries(hssHaptic PUBLIC PkgConfig::HIDAPI)
  target_compile_definitions(hssHaptic PUBLIC HSS_HAVE_HIDAPI)
endif()
target_link_libraries(hssHaptic PUBLIC rt)
# The force map (Common/, VTK-free) is the default output filter.
target_link_libraries(hssHaptic PRIVATE hssForceMap)
target_compile_definitions(hssHaptic PRIVATE HSS_HAVE_FORCE_MAP)
set_target_properties(hssHaptic PROPERTIES
  OUTPUT_NAME hssHaptic
  VERSION "${PROJECT_VERSION}" SOVERSION 1)
install(TARGETS hssHaptic LIBRARY DESTINATION lib ARCHIVE DESTINATION lib)

set(HSS_FF_REPORT_DESCRIPTOR "${CMAKE_CURRENT_SOURCE_DIR}/hss-ff-report-descriptor.txt")

if(BUILD_TESTING)
  add_subdirectory(Testing)
endif()
