cmake_minimum_required(VERSION 3.16)
project(HSS VERSION 0.1.0 LANGUAGES C CXX)

# Release unless told otherwise.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BUILD_TESTING "Build the tests" ON)
option(BUILD_SHARED_LIBS "Build the HSS modules as shared libraries" ON)
option(HSS_WRAP_PYTHON "Wrap the VTK modules for Python (package hss)" ON)
option(HSS_BUILD_APP "Build the Qt5 training application" ON)
option(HSS_RENDERING_TESTS "Add tests that need an X display (run them under xvfb-run)" ON)

# VTK's Python is Debian's /usr/bin/python3, not whatever is first on PATH.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python used by VTK")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")

# HSS_SANITIZE (ASan+UBSan) and HSS_TSAN (ThreadSanitizer), one at a time.
include("${CMAKE_CURRENT_SOURCE_DIR}/cmake/HSSSanitizers.cmake")

include(CTest)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(HSSDependencies)

# ---- the VTK-free common library (Common/: numbers, CSV) --------------------
# Always built: the VTK modules and the haptic layer link it.
add_subdirectory(Common)

# ---- VTK modules (Filters/*, Widgets) -------------------------------------
set(hss_module_roots "${CMAKE_CURRENT_SOURCE_DIR}/Filters")
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/Widgets/vtk.module")
  list(APPEND hss_module_roots "${CMAKE_CURRENT_SOURCE_DIR}/Widgets")
endif()
vtk_module_find_modules(hss_module_files ${hss_module_roots})
# Developer knob: HSS_ONLY="Collision;Meshing" builds just those module
# folders (and skips the plain parts not listed, e.g. add "HapticDevice");
# Filters/Core, which every module depends on, is always kept.
set(HSS_ONLY "" CACHE STRING "Build only these module/top-level folders (developer option)")
if(HSS_ONLY)
  set(kept)
  foreach(f IN LISTS hss_module_files)
    get_filename_component(d "${f}" DIRECTORY)
    get_filename_component(d "${d}" NAME)
    if(d IN_LIST HSS_ONLY OR d STREQUAL "Core")
      list(APPEND kept "${f}")
    endif()
  endforeach()
  set(hss_module_files ${kept})
endif()

vtk_module_scan(
  MODULE_FILES        ${hss_module_files}
  WANT_BY_DEFAULT     ON
  PROVIDES_MODULES    hss_modules
  ENABLE_TESTS        "${BUILD_TESTING}")

# ExternalData needs an object store even when baselines are plain files.
set(ExternalData_OBJECT_STORES "${CMAKE_BINARY_DIR}/ExternalData/Objects")
vtk_module_build(
  MODULES             ${hss_modules}
  INSTALL_EXPORT      HSS
  ARCHIVE_DESTINATION "lib"
  HEADERS_DESTINATION "include/hss"
  CMAKE_DESTINATION   "lib/cmake/hss"
  LIBRARY_DESTINATION "lib"
  RUNTIME_DESTINATION "bin"
  LICENSE_DESTINATION "share/licenses/hss"
  TEST_DIRECTORY_NAME "Testing"
  TEST_DATA_TARGET    HSSTestData
  TEST_INPUT_DATA_DIRECTORY  "${CMAKE_CURRENT_SOURCE_DIR}/Testing/Data"
  TEST_OUTPUT_DATA_DIRECTORY "${CMAKE_BINARY_DIR}/ExternalData/Testing"
  VERSION             "${PROJECT_VERSION}"
  SOVERSION           "1")

# The package for projects outside the tree: find_package(HSS) with the
# installed prefix on CMAKE_PREFIX_PATH (Testing/Install builds one).
set(hss_config_vtk_components ${hss_vtk_components})
list(FILTER hss_config_vtk_components EXCLUDE REGEX "^Testing|^GUISupportQt$|^Python$|^WrappingPythonCore$")
list(JOIN hss_config_vtk_components " " hss_config_vtk_components)
configure_file("${CMAKE_CURRENT_SOURCE_DIR}/cmake/HSSConfig.cmake.in"
  "${CMAKE_BINARY_DIR}/HSSConfig.cmake" @ONLY)
include(CMakePackageConfigHelpers)
write_basic_package_version_file("${CMAKE_BINARY_DIR}/HSSConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}" COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_BINARY_DIR}/HSSConfig.cmake" "${CMAKE_BINARY_DIR}/HSSConfigVersion.cmake"
  "${CMAKE_CURRENT_SOURCE_DIR}/cmake/HSSThirdParty.cmake"
  DESTINATION "lib/cmake/hss")

if(BUILD_TESTING AND TARGET HSSTestData)
  ExternalData_add_target(HSSTestData)
endif()

if(HSS_WRAP_PYTHON)
  include(HSSPython)
endif()

# ---- plain C++ parts --------------------------------------------------------
foreach(dir HapticDevice Data App Testing)
  if(HSS_ONLY AND NOT dir IN_LIST HSS_ONLY AND NOT dir STREQUAL "App" AND NOT dir STREQUAL "Testing")
    continue()
  endif()
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()
