# The command-line tool build/bin/hss. Each subcommand lives in its own
# hssCmd*.cxx file and is listed in hssCommands.h / hss.cxx.
file(GLOB hss_cli_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/hssCmd*.cxx")
add_executable(hss hss.cxx hssCliUtil.cxx ${hss_cli_sources})
target_include_directories(hss PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(hss PRIVATE ${hss_modules} VTK::jsoncpp VTK::CommonCore VTK::IOXML glm::glm)
foreach(lib hssData hssHaptic)
  if(TARGET ${lib})
    target_link_libraries(hss PRIVATE ${lib})
  endif()
endforeach()
install(TARGETS hss RUNTIME DESTINATION bin)
