# Third-party libraries of the HSS modules that are not VTK: GLM, threads and
# TetGen (which has no CMake config: HSS::tetgen, compiled with -DTETLIBRARY).
# Shared by the main build and the ParaView plugin build.
find_package(glm REQUIRED)
find_package(Threads REQUIRED)
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
find_library(TETGEN_LIBRARY tet REQUIRED)
if(NOT TARGET HSS::tetgen)
  add_library(HSS::tetgen INTERFACE IMPORTED)
  set_target_properties(HSS::tetgen PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${TETGEN_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${TETGEN_LIBRARY}"
    INTERFACE_COMPILE_DEFINITIONS "TETLIBRARY")
endif()
