# The force map (hssForceMap.h) is the VTK-free library Common/hssForceMap.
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
    hssBacktrack.h
    hssExcisionScore.h
    hssHapticPlanes.h
    hssPhysicsRunner.h
    hssPort.h
    hssTopologyEdit.h
    hssTripleBuffer.h
    hssSimulation.h)
vtk_module_link(HSS::FiltersResponse PUBLIC hssForceMap PRIVATE hssCommon)
