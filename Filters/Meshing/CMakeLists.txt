set(classes
  vtkHSSINRReader
  vtkHSSLabelSurface
  vtkHSSTetGenMesher
  vtkHSSTetQuality)

vtk_module_add_module(HSS::FiltersMeshing
  CLASSES ${classes}
  SOURCES hssINRHeader.cxx hssMeshQuality.cxx hssTetGenProcess.cxx
  PRIVATE_HEADERS hssTetGenProcess.h
  HEADERS hssINRHeader.h hssMeshQuality.h)
vtk_module_link(HSS::FiltersMeshing PRIVATE HSS::tetgen hssCommon)

# hss-tetgen: the helper executable that runs TetGen in a child process for
# the filters (posix_spawn, hssTetGenProcess.h). The library finds it next to
# itself (../libexec, ../bin) or at its build-tree path.
add_executable(hss-tetgen hssTetGenHelper.cxx hssTetGenProcess.cxx)
target_link_libraries(hss-tetgen PRIVATE HSS::tetgen)
vtk_module_definitions(HSS::FiltersMeshing PRIVATE
  "HSS_TETGEN_HELPER_BUILD_PATH=\"$<TARGET_FILE:hss-tetgen>\"")
vtk_module_depend(HSS::FiltersMeshing hss-tetgen)
install(TARGETS hss-tetgen RUNTIME DESTINATION libexec)
