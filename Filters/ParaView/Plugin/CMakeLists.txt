# The plugin: the HSS modules (built here against ParaView's VTK) and their
# server-manager XML (menu category "HSS").
paraview_add_plugin(HSSPlugin
  VERSION            "${PROJECT_VERSION}"
  REQUIRED_ON_SERVER
  MODULES            ${HSS_PLUGIN_MODULES}
  MODULE_FILES       ${HSS_PLUGIN_MODULE_FILES}
  MODULE_ARGS        TEST_DIRECTORY_NAME NONE
  SERVER_MANAGER_XML ${HSS_PLUGIN_XML})
