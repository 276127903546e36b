# hss-app: the Qt5 training application, and hssAppCore, its Qt-free part
# (scene controller, device session, metrics, view, headless runs).
set(hss_app_needs HSS::Widgets HSS::FiltersResponse hssForceMap hssHaptic)
foreach(t IN LISTS hss_app_needs)
  if(NOT TARGET ${t})
    message(STATUS "hss-app: not built, ${t} is missing")
    return()
  endif()
endforeach()
find_package(Qt5 REQUIRED COMPONENTS Widgets)

add_library(hssAppCore STATIC
  hssAppArgs.cxx
  hssAppData.cxx
  hssAppView.cxx
  hssCellPatch.cxx
  hssDeviceSession.cxx
  hssExcisionTracker.cxx
  hssFigure7.cxx
  hssHeadless.cxx
  hssSceneController.cxx
  hssSessionScript.cxx
  hssTrainingMetrics.cxx
  hssTrainingSession.cxx
  hssViewShadows.cxx)
target_include_directories(hssAppCore PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(hssAppCore PRIVATE
  HSS_APP_SCENES_DIR="${PROJECT_SOURCE_DIR}/Data/scenes")
target_link_libraries(hssAppCore
  PUBLIC
    HSS::Widgets
    HSS::FiltersResponse
    hssForceMap
    hssHaptic
    VTK::CommonCore
    VTK::CommonDataModel
    VTK::RenderingCore
  PRIVATE
    VTK::FiltersGeometry
    VTK::IOImage
    VTK::IOXML
    VTK::RenderingOpenGL2
    VTK::TestingRendering
    VTK::jsoncpp)

set(CMAKE_AUTOMOC ON)
add_executable(hss-app
  hssAppMain.cxx
  qHSSForcePlot.cxx
  qHSSMainWindow.cxx)
target_link_libraries(hss-app PRIVATE
  hssAppCore
  Qt5::Widgets
  VTK::IOImage
  VTK::GUISupportQt
  VTK::InteractionStyle
  VTK::RenderingFreeType
  VTK::RenderingOpenGL2)
vtk_module_autoinit(TARGETS hss-app hssAppCore
  MODULES
    HSS::Widgets
    VTK::InteractionStyle
    VTK::RenderingFreeType
    VTK::RenderingOpenGL2)
install(TARGETS hss-app RUNTIME DESTINATION bin)
