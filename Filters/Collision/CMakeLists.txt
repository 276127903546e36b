set(classes
  vtkHSSCollisionDetection)
# The plain C++ kernel's header is installed (hssSimulation.h includes it),
# not Python-wrapped; the VTK conversion helpers stay private to the tree.
set(private_headers
  hssCollisionVTK.h)
set(sources
  hssCollisionKernel.cxx
  hssCollisionVTK.cxx)

vtk_module_add_module(HSS::FiltersCollision
  CLASSES ${classes}
  SOURCES ${sources}
  NOWRAP_HEADERS hssCollisionKernel.h
  PRIVATE_HEADERS ${private_headers})
vtk_module_link(HSS::FiltersCollision PRIVATE glm::glm hssCommon)
# The narrow phase's face rule needs every evaluation of a face's plane test
# to be the same floating-point expression: no FMA contraction.
set_source_files_properties(hssCollisionKernel.cxx PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
