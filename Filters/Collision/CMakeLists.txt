set(classes
  vtkHSSCollisionDetection)
# Plain C++ kernel headers: not Python-wrapped, used by the CLI and by other
# modules' kernels (the haptic thread calls them without a pipeline).
set(private_headers
  hssCollisionKernel.h
  hssCollisionVTK.h)
set(sources
  hssCollisionKernel.cxx
  hssCollisionVTK.cxx)

vtk_module_add_module(HSS::FiltersCollision
  CLASSES ${classes}
  SOURCES ${sources}
  PRIVATE_HEADERS ${private_headers})
vtk_module_link(HSS::FiltersCollision PRIVATE glm::glm)
# The narrow phase's face rule needs every evaluation of a face's plane test
# to be the same floating-point expression: no FMA contraction.
set_source_files_properties(hssCollisionKernel.cxx PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
