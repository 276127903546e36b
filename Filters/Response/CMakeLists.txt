# The force map is a plain static library (no VTK) so that the haptic layer
# can link it directly; the VTK module links it too.
add_library(hssForceMap STATIC hssForceMap.cxx)
set_target_properties(hssForceMap PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(hssForceMap PUBLIC
  "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>" "$<INSTALL_INTERFACE:include/hss>")
target_compile_features(hssForceMap PUBLIC cxx_std_17)
install(TARGETS hssForceMap EXPORT HSS ARCHIVE DESTINATION lib)

vtk_module_add_module(HSS::FiltersResponse
  CLASSES
    vtkHSSCollisionResponse
    vtkHSSForceFilter
  SOURCES
    hssBacktrack.cxx
    hssExcisionScore.cxx
    hssHapticPlanes.cxx
    hssPhysicsRunner.cxx
    hssPort.cxx
    hssSimulation.cxx
    hssSimulationCut.cxx
    hssSimulationInstrument.cxx
    hssTopologyEdit.cxx
    hssSimulationOptions.cxx
    hssSimulationScene.cxx
  NOWRAP_HEADERS
    hssForceMap.h
    hssBacktrack.h
    hssExcisionScore.h
    hssHapticPlanes.h
    hssPhysicsRunner.h
    hssPort.h
    hssTopologyEdit.h
    hssTripleBuffer.h
    hssSimulation.h)
vtk_module_link(HSS::FiltersResponse PUBLIC hssForceMap PRIVATE hssCommon)
