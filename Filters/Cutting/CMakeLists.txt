vtk_module_add_module(HSS::FiltersCutting
  CLASSES
    vtkHSSTissueCut
  SOURCES
    hssBladePath.cxx
    hssTetCut.cxx
  NOWRAP_HEADERS
    hssBladePath.h
    hssTetCut.h)
vtk_module_link(HSS::FiltersCutting PUBLIC glm::glm PRIVATE hssCommon)
