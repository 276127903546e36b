set(classes
  vtkHSSINRReader
  vtkHSSLabelSurface
  vtkHSSTetGenMesher
  vtkHSSTetQuality)

vtk_module_add_module(HSS::FiltersMeshing
  CLASSES ${classes}
  SOURCES hssMeshQuality.cxx hssTetGenProcess.cxx
  PRIVATE_HEADERS hssTetGenProcess.h
  HEADERS hssMeshQuality.h)
vtk_module_link(HSS::FiltersMeshing PRIVATE HSS::tetgen)
