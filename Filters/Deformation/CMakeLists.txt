vtk_module_add_module(HSS::FiltersDeformation
  CLASSES
    vtkHSSTissueModel
  SOURCES
    hssFemElement.cxx
    hssFemValidation.cxx
    hssTetModel.cxx
    hssTetModelEdit.cxx
  NOWRAP_HEADERS
    hssFemElement.h
    hssFemValidation.h
    hssTetModel.h)
vtk_module_link(HSS::FiltersDeformation PUBLIC glm::glm)
