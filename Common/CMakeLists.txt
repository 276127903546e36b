# The VTK-free pieces every part shares: number and CSV parsing (hssParse.h).
# A plain static library (no VTK, no Qt) built before the VTK modules, so that
# the modules and the haptic layer link the same code.
add_library(hssCommon STATIC hssParse.cxx)
set_target_properties(hssCommon PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(hssCommon PUBLIC
  "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>" "$<INSTALL_INTERFACE:include/hss>")
target_compile_features(hssCommon PUBLIC cxx_std_17)
install(TARGETS hssCommon EXPORT HSS ARCHIVE DESTINATION lib)
install(FILES hssParse.h DESTINATION include/hss)

if(BUILD_TESTING)
  add_subdirectory(Testing)
endif()
