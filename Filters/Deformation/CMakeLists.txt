vtk_module_add_module(HSS::FiltersDeformation
  CLASSES
    vtkHSSTissueModel
  SOURCES
    hssFemElement.cxx
    hssFemValidation.cxx
    hssTetModel.cxx
    hssTetModelEdit.cxx
    hssTetModelSchedule.cxx
    hssXpbdKernels.cxx
  NOWRAP_HEADERS
    hssFemElement.h
    hssFemValidation.h
    hssTetModel.h
    hssXpbdKernels.h)
vtk_module_link(HSS::FiltersDeformation PUBLIC glm::glm)
