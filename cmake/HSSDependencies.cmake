# Every VTK module the project links, test modules included (a module that is
# only reached through another one's link interface fails at generate time).
set(hss_vtk_components
  CommonCore CommonDataModel CommonExecutionModel CommonMath CommonMisc
  CommonSystem CommonTransforms ParallelCore
  FiltersCore FiltersGeneral FiltersGeometry FiltersModeling FiltersSources
  FiltersExtraction FiltersVerdict
  ImagingCore ImagingGeneral ImagingMorphological
  IOCore IOImage IOLegacy IOXML IOXMLParser
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
  InteractionStyle InteractionWidgets
  TestingCore TestingRendering
  jsoncpp zlib)
if(HSS_WRAP_PYTHON)
  list(APPEND hss_vtk_components Python WrappingPythonCore)
endif()
if(HSS_BUILD_APP)
  list(APPEND hss_vtk_components GUISupportQt ViewsContext2D ChartsCore RenderingContext2D RenderingContextOpenGL2)
endif()
find_package(VTK 9.1 REQUIRED COMPONENTS ${hss_vtk_components})

include(HSSThirdParty)

find_package(PkgConfig REQUIRED)
pkg_check_modules(HIDAPI IMPORTED_TARGET hidapi-hidraw)
if(BUILD_TESTING)
  find_package(GTest)
  find_package(benchmark)
endif()
