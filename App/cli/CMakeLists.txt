# The command-line tool build/bin/hss. Each subcommand lives in its own
# hssCmd*.cxx file, declared in hssCommands.h and listed in hss.cxx's table;
# a subcommand is compiled only when the part it needs is built.
set(hss_cli_sources hss.cxx hssCliUtil.cxx)
set(hss_cli_libs hssCommon VTK::jsoncpp VTK::CommonCore VTK::IOXML glm::glm)
macro(hss_cli_part target)
  if(TARGET ${target})
    foreach(cmd ${ARGN})
      if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/hssCmd${cmd}.cxx")
        list(APPEND hss_cli_sources "hssCmd${cmd}.cxx")
      endif()
    endforeach()
    list(APPEND hss_cli_libs ${target})
  endif()
endmacro()
hss_cli_part(hssData Data)
hss_cli_part(HSS::FiltersCollision Collide BenchCollision)
hss_cli_part(HSS::FiltersResponse Simulate BenchResponse)
hss_cli_part(HSS::FiltersCutting Cut BenchCutting)
hss_cli_part(HSS::FiltersDeformation Validate)
hss_cli_part(hssHaptic Devices DeviceMonitor BenchHaptic HapticServer BenchRealtime)

# Plots (hssCliPlot.cxx) through VTK's charts where the build has them (the
# ASan pass configures without: WritePlotPNG then says so).
list(APPEND hss_cli_sources hssCliPlot.cxx)
set(hss_cli_charts OFF)
# VTK's config may define every module's target; only the requested ones count
# (hss_vtk_components: HSS_BUILD_APP asks for the charts).
if("ChartsCore" IN_LIST hss_vtk_components AND TARGET VTK::ChartsCore AND TARGET VTK::ViewsContext2D
    AND TARGET VTK::RenderingContextOpenGL2)
  set(hss_cli_charts ON)
  list(APPEND hss_cli_libs VTK::ChartsCore VTK::ViewsContext2D VTK::RenderingContext2D
    VTK::RenderingContextOpenGL2 VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::InteractionStyle
    VTK::IOImage)
endif()

add_executable(hss ${hss_cli_sources})
target_include_directories(hss PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(hss PRIVATE ${hss_modules} ${hss_cli_libs})
# The default scenes' root (hss::cli::SourceRoot).
set_source_files_properties(hssCliUtil.cxx PROPERTIES
  COMPILE_DEFINITIONS "HSS_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
if(hss_cli_charts)
  target_compile_definitions(hss PRIVATE HSS_CLI_CHARTS)
  vtk_module_autoinit(TARGETS hss MODULES VTK::RenderingOpenGL2 VTK::RenderingContextOpenGL2
    VTK::RenderingFreeType VTK::InteractionStyle)
endif()
install(TARGETS hss RUNTIME DESTINATION bin)
