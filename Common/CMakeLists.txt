# The VTK-free pieces every part shares: number and CSV parsing (hssParse.h)
# and the haptic output's force map (hssForceMap.h). Plain static libraries
# (no VTK, no Qt) built before the VTK modules, so that the modules and the
# haptic layer link the same code; installed with the SDK (export HSS).
function(hss_common_library name header)
  add_library(${name} STATIC ${ARGN})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${name} PUBLIC
    "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>" "$<INSTALL_INTERFACE:include/hss>")
  target_compile_features(${name} PUBLIC cxx_std_17)
  install(TARGETS ${name} EXPORT HSS ARCHIVE DESTINATION lib)
  install(FILES ${header} DESTINATION include/hss)
endfunction()

hss_common_library(hssCommon hssParse.h hssParse.cxx)
# The haptic layer links the force map directly, the response module
# (hssSimulation.h) publicly.
hss_common_library(hssForceMap hssForceMap.h hssForceMap.cxx)

if(BUILD_TESTING)
  add_subdirectory(Testing)
endif()
