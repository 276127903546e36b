vtk_module_add_module(HSS::FiltersDeformation
  CLASSES
    vtkHSSTissueModel
  SOURCES
    hssFemElement.cxx
    hssFemValidation.cxx
    hssSweepPartner.cxx
    hssTetModel.cxx
    hssTetModelEdit.cxx
    hssTetModelSchedule.cxx
    hssXpbdFemBatch.cxx
    hssXpbdKernels.cxx
  NOWRAP_HEADERS
    hssFemElement.h
    hssFemLog.h
    hssFemValidation.h
    hssSweepPartner.h
    hssTetModel.h
    hssXpbdFemBatch.h
    hssXpbdKernels.h)
find_package(Threads REQUIRED)
vtk_module_link(HSS::FiltersDeformation PUBLIC glm::glm PRIVATE Threads::Threads)
# The batched FEM kernel gives the scalar kernel's bits lane by lane: no
# contraction into FMA (its AVX2 and AVX-512 clones could), and sqrt without
# errno so that it vectorises; its log is hssFemLog.h's, as the scalar code's.
# (-Wno-psabi: the vector helpers it calls are always inlined, never called
# across the ABI the warning is about.)
set_source_files_properties(hssXpbdFemBatch.cxx PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno;-Wno-psabi")
