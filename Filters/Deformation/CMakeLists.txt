vtk_module_add_module(HSS::FiltersDeformation
  CLASSES
    vtkHSSTissueModel
  SOURCES
    hssFemElement.cxx
    hssFemValidation.cxx
    hssTetModel.cxx
    hssTetModelEdit.cxx
    hssTetModelSchedule.cxx
    hssXpbdFemBatch.cxx
    hssXpbdKernels.cxx
  NOWRAP_HEADERS
    hssFemElement.h
    hssFemValidation.h
    hssTetModel.h
    hssXpbdFemBatch.h
    hssXpbdKernels.h)
vtk_module_link(HSS::FiltersDeformation PUBLIC glm::glm)
# The batched FEM kernel gives the scalar kernel's bits lane by lane: no
# contraction into FMA (its AVX2 and AVX-512 clones could), and sqrt without
# errno so that it vectorises.
set_source_files_properties(hssXpbdFemBatch.cxx PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
