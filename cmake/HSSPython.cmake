# Python wrapping of every HSS VTK module into the package `hss`.
set(hss_python_destination "lib/python3/dist-packages")
vtk_module_wrap_python(
  MODULES             ${hss_modules}
  TARGET              HSS::Python
  WRAPPED_MODULES     hss_wrapped_modules
  PYTHON_PACKAGE      "hss"
  MODULE_DESTINATION  "${hss_python_destination}"
  CMAKE_DESTINATION   "lib/cmake/hss"
  LIBRARY_DESTINATION "lib"
  INSTALL_HEADERS     OFF
  BUILD_STATIC        OFF)

set(hss_python_imports "")
foreach(mod IN LISTS hss_wrapped_modules)
  get_property(libname GLOBAL PROPERTY "_vtk_module_${mod}_library_name")
  string(APPEND hss_python_imports "from .${libname} import *  # noqa: F401,F403\n")
endforeach()
set(hss_init "${CMAKE_BINARY_DIR}/${hss_python_destination}/hss/__init__.py")
file(GENERATE OUTPUT "${hss_init}" CONTENT
"\"\"\"HSS: haptic surgery simulator filters for VTK.\"\"\"
import vtkmodules.vtkCommonCore  # noqa: F401  (VTK first, then the HSS modules)
${hss_python_imports}")
install(FILES "${hss_init}" DESTINATION "${hss_python_destination}/hss")
