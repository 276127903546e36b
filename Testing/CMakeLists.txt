# Integration tests, regression-image baselines (Testing/Data) and benchmarks.
if(NOT BUILD_TESTING)
  return()
endif()

# Every test that needs the project's meshes depends on this fixture, which
# runs `hss data` into the build tree (cached: quick after the first run).
set(HSS_TEST_DATA_DIR "${CMAKE_BINARY_DIR}/Data" CACHE INTERNAL "Generated meshes for tests")
add_test(NAME hss.data.generate COMMAND hss data --out "${HSS_TEST_DATA_DIR}")
set_tests_properties(hss.data.generate PROPERTIES FIXTURES_SETUP HSSData TIMEOUT 900)

file(GLOB hss_testing_dirs LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(d IN LISTS hss_testing_dirs)
  if(IS_DIRECTORY "${d}" AND EXISTS "${d}/CMakeLists.txt")
    add_subdirectory("${d}")
  endif()
endforeach()
