# HSS plugin for ParaView 5.11: a second build of the HSS vtk.module sources
# (Filters/Meshing, Filters/Collision, ...) against ParaView's bundled VTK 9.2.
# A separate CMake project, never added by the main (VTK 9.1) build: this
# folder has no vtk.module. Build it with scripts/paraview-plugin.sh build DIR,
# which provides the private mount namespace find_package(ParaView) needs on
# Debian (see that script). Never load this plugin and the VTK 9.1 build of
# the same modules into one process.
cmake_minimum_required(VERSION 3.16)
project(HSSParaView VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(BUILD_SHARED_LIBS ON)
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python used by ParaView")

find_package(ParaView 5.11 REQUIRED)
if(NOT PARAVIEW_USE_PYTHON OR NOT PARAVIEW_USE_MPI)
  message(FATAL_ERROR "The HSS plugin tests need a ParaView with Python and MPI.")
endif()
include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")

# Third-party libraries of the HSS modules, as the main build names them.
include("${CMAKE_CURRENT_SOURCE_DIR}/../../cmake/HSSThirdParty.cmake")
# The VTK-free libraries the modules link (Common/: hssCommon, hssForceMap).
set(hss_saved_testing "${BUILD_TESTING}")
set(BUILD_TESTING OFF)
add_subdirectory("${CMAKE_CURRENT_SOURCE_DIR}/../../Common" common)
set(BUILD_TESTING "${hss_saved_testing}")

# The HSS modules that have landed (a vtk.module, a CMakeLists.txt and the
# source of their main class) and the server-manager XML of each ("-": a
# module of shared code, no filters of its own):
# folder|module|XML|main class. Later modules are added to this table.
get_filename_component(hss_filters_dir "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
set(hss_plugin_table
  "Core|HSS::FiltersCore|-|hssGridVTK"
  "Meshing|HSS::FiltersMeshing|hssMeshing.xml|vtkHSSTetGenMesher"
  "Collision|HSS::FiltersCollision|hssCollision.xml|vtkHSSCollisionDetection"
  "Deformation|HSS::FiltersDeformation|hssDeformation.xml|vtkHSSTissueModel"
  "Cutting|HSS::FiltersCutting|hssCutting.xml|vtkHSSTissueCut"
  "Response|HSS::FiltersResponse|hssResponse.xml|vtkHSSCollisionResponse")
set(HSS_PLUGIN_MODULES "")
set(HSS_PLUGIN_MODULE_FILES "")
set(HSS_PLUGIN_XML "")
foreach(entry IN LISTS hss_plugin_table)
  string(REPLACE "|" ";" entry "${entry}")
  list(GET entry 0 dir)
  list(GET entry 1 module)
  list(GET entry 2 xml)
  list(GET entry 3 class)
  if(EXISTS "${hss_filters_dir}/${dir}/vtk.module" AND
     EXISTS "${hss_filters_dir}/${dir}/CMakeLists.txt" AND
     EXISTS "${hss_filters_dir}/${dir}/${class}.cxx")
    list(APPEND HSS_PLUGIN_MODULES "${module}")
    list(APPEND HSS_PLUGIN_MODULE_FILES "${hss_filters_dir}/${dir}/vtk.module")
    if(NOT xml STREQUAL "-")
      list(APPEND HSS_PLUGIN_XML "${xml}")
    endif()
  endif()
endforeach()
if(NOT HSS_PLUGIN_MODULES)
  message(FATAL_ERROR "No HSS module found under ${hss_filters_dir}.")
endif()
message(STATUS "HSS plugin modules: ${HSS_PLUGIN_MODULES}")

paraview_plugin_scan(
  PLUGIN_FILES      "${CMAKE_CURRENT_SOURCE_DIR}/Plugin/paraview.plugin"
  PROVIDES_PLUGINS  hss_plugins
  ENABLE_BY_DEFAULT ON
  HIDE_PLUGINS_FROM_CACHE ON)
paraview_plugin_build(
  RUNTIME_DESTINATION   "${CMAKE_INSTALL_BINDIR}"
  LIBRARY_DESTINATION   "${CMAKE_INSTALL_LIBDIR}"
  LIBRARY_SUBDIRECTORY  "${PARAVIEW_PLUGIN_SUBDIR}"
  PLUGINS               ${hss_plugins})

# scripts/paraview-plugin.sh reads the plugin's path from here.
file(GENERATE OUTPUT "${CMAKE_BINARY_DIR}/hss-plugin-path.txt"
  CONTENT "$<TARGET_FILE:HSSPlugin>\n")
