# The plain C++ helpers of this module are installed (the modules' headers
# include them), not Python-wrapped: the module has no VTK classes.
vtk_module_add_module(HSS::FiltersCore
  SOURCES hssGridVTK.cxx
  NOWRAP_HEADERS hssGridVTK.h)
