#The real CT label image(libcgal - demo's data.tar.gz) is extracted at test
#time into the build tree; the other tests write or build their inputs.
set(hss_cgal_data "/usr/share/doc/libcgal-dev/data.tar.gz")
set(hss_liver_dir "${CMAKE_CURRENT_BINARY_DIR}/cgal")

if(NOT TARGET GTest::gtest_main)
  find_package(GTest REQUIRED)
endif()
# One executable, one ctest per suite. The tests write their files into
# Testing/Temporary; the liver test reads the extracted image.
add_executable(hssMeshingTest
  TestHSSINRReader.cxx
  TestHSSMeshQuality.cxx
  TestHSSTetGenMesher.cxx
  TestHSSLabelSurface.cxx
  TestHSSLiverMesh.cxx)
target_compile_definitions(hssMeshingTest PRIVATE
  HSS_MESHING_TEST_DIR="${CMAKE_BINARY_DIR}/Testing/Temporary"
  HSS_LIVER_INR="${hss_liver_dir}/data/images/liver.inr.gz")
# The reader test writes .inr.gz files with zlib itself.
find_package(ZLIB REQUIRED)
target_link_libraries(hssMeshingTest PRIVATE HSS::FiltersMeshing VTK::CommonCore
  VTK::CommonDataModel VTK::CommonExecutionModel VTK::FiltersCore VTK::FiltersGeneral
  VTK::FiltersSources VTK::ImagingCore VTK::TestingCore VTK::zlib ZLIB::ZLIB GTest::gtest_main)
foreach(suite IN ITEMS INRReader MeshQuality TetGenMesher LabelSurface LiverMesh)
  add_test(NAME hss.meshing.${suite} COMMAND hssMeshingTest --gtest_filter=${suite}.*)
endforeach()
file(MAKE_DIRECTORY "${CMAKE_BINARY_DIR}/Testing/Temporary")

file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/extract-liver.cmake"
"file(MAKE_DIRECTORY \"${hss_liver_dir}\")
execute_process(COMMAND tar -xzf \"${hss_cgal_data}\" -C \"${hss_liver_dir}\" data/images/liver.inr.gz
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR \"cannot extract liver.inr.gz from ${hss_cgal_data} (install libcgal-demo)\")
endif()
")
add_test(NAME hssFiltersMeshing.ExtractLiver
  COMMAND ${CMAKE_COMMAND} -P "${CMAKE_CURRENT_BINARY_DIR}/extract-liver.cmake")
set_tests_properties(hssFiltersMeshing.ExtractLiver PROPERTIES FIXTURES_SETUP HSSLiverImage)
set_tests_properties(hss.meshing.LiverMesh PROPERTIES
  FIXTURES_REQUIRED HSSLiverImage)

# Fuzz test of the INRIA header parser and of the reader from memory
# (Testing/Fuzz/hssFuzz.h), 100k inputs (also under ASan+UBSan).
add_executable(hssINRFuzz hssINRFuzz.cxx)
target_include_directories(hssINRFuzz PRIVATE "${PROJECT_SOURCE_DIR}/Testing/Fuzz")
target_link_libraries(hssINRFuzz PRIVATE HSS::FiltersMeshing VTK::CommonCore VTK::CommonDataModel
  VTK::CommonExecutionModel VTK::TestingCore)
add_test(NAME hss.meshing.fuzz.INRReader COMMAND hssINRFuzz --iterations 100000)
set_tests_properties(hss.meshing.fuzz.INRReader PROPERTIES LABELS fuzz TIMEOUT 300)
