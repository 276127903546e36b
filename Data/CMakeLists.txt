# hssData: the generators of the project's meshes (synthetic blocks and
# ellipsoids, clinical organs from a label image) and `hss data`'s catalog.
add_library(hssData STATIC
  Generators/hssDataBlocks.cxx
  Generators/hssDataDense.cxx
  Generators/hssDataShapes.cxx
  Generators/hssDataGenerate.cxx
  scenes/hssDataCatalog.cxx)
set_target_properties(hssData PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(hssData PUBLIC
  "${CMAKE_CURRENT_SOURCE_DIR}/Generators"
  "${CMAKE_CURRENT_SOURCE_DIR}/scenes")
target_link_libraries(hssData
  PUBLIC
    HSS::FiltersMeshing
    VTK::CommonCore
    VTK::CommonDataModel
    VTK::jsoncpp
  PRIVATE
    VTK::CommonExecutionModel
    VTK::CommonSystem
    VTK::FiltersCore
    VTK::FiltersSources
    VTK::ImagingCore
    VTK::IOXML)
