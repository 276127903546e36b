vtk_module_add_module(HSS::FiltersCutting
  SOURCES
    hssTetCut.cxx
  NOWRAP_HEADERS
    hssTetCut.h)
vtk_module_link(HSS::FiltersCutting PUBLIC glm::glm)
