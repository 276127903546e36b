vtk_module_add_module(HSS::FiltersDeformation
  CLASSES
    vtkHSSTissueModel
  SOURCES
    hssTetModel.cxx
  NOWRAP_HEADERS
    hssTetModel.h)
vtk_module_link(HSS::FiltersDeformation PUBLIC glm::glm)
