# The ParaView plugin (Filters/ParaView) in ParaView's own processes: the first
# test builds it with scripts/paraview-plugin.sh (installing the ParaView 5.11
# SDK when missing: minutes on a fresh machine), the others run pvbatch on 1
# and 2 MPI ranks and compare its contacts, pair by pair, with `hss collide`.
# The driver runs under /usr/bin/python3; every ParaView program runs in the
# script's private mount namespace, never in a process with VTK 9.1.
if(NOT TARGET hss OR NOT TARGET HSS::FiltersCollision)
  return()
endif()

set(hss_pv_dir "${CMAKE_BINARY_DIR}/paraview")
set(hss_pv_work "${CMAKE_CURRENT_BINARY_DIR}/out")
set(hss_pv_driver /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/hss_pv_test.py")
set(hss_pv_common --plugin-dir "${hss_pv_dir}" --manifest "${HSS_TEST_DATA_DIR}/manifest.json"
  --work "${hss_pv_work}")

add_test(NAME hss.paraview.plugin.build
  COMMAND bash "${PROJECT_SOURCE_DIR}/scripts/paraview-plugin.sh" build "${hss_pv_dir}")
# COST: started first (ctest -j starts the costliest ready test first), so
# that the MPI jobs after it, one at a time, run beside the other tests
# instead of after them.
set_tests_properties(hss.paraview.plugin.build PROPERTIES
  FIXTURES_SETUP HSSParaView LABELS "paraview;python" TIMEOUT 900 COST 1000)

# Every proxy of the plugin is there, with its properties.
add_test(NAME hss.paraview.proxies COMMAND ${hss_pv_driver} proxies ${hss_pv_common})
set_tests_properties(hss.paraview.proxies PROPERTIES
  FIXTURES_REQUIRED HSSParaView LABELS "paraview;python" TIMEOUT 120)

# Scene B: 100 blocks; scene A: liver and kidney (clinical).
foreach(scene B A)
  foreach(ranks 1 2)
    set(name hss.paraview.collide.${scene}.np${ranks})
    add_test(NAME ${name} COMMAND ${hss_pv_driver} collide ${hss_pv_common}
      --hss "$<TARGET_FILE:hss>" --scene ${scene} --ranks ${ranks})
    # One MPI job at a time: two would share the two cores.
    set_tests_properties(${name} PROPERTIES
      FIXTURES_REQUIRED "HSSData;HSSParaView" RESOURCE_LOCK hss_mpi
      LABELS "paraview;python" TIMEOUT 300 COST 500)
  endforeach()
endforeach()

if(HSS_RENDERING_TESTS)
  # The example script's screenshot (scene D) against a baseline image.
  # On an X server of its own: pvbatch aborts when the shared one refuses it.
  # Tests that start their own X server hold hss_own_xserver: xvfb-run -a
  # picks the first free display, and two starting at once can pick the same.
  add_test(NAME hss.paraview.example.screenshot
    COMMAND xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" ${hss_pv_driver} screenshot ${hss_pv_common}
    --scene D --baseline "${CMAKE_CURRENT_SOURCE_DIR}/Baseline/hss_collide_D.png")
  set_tests_properties(hss.paraview.example.screenshot PROPERTIES
    FIXTURES_REQUIRED "HSSData;HSSParaView" RESOURCE_LOCK "hss_mpi;hss_own_xserver"
    LABELS "paraview;python;rendering" TIMEOUT 300 COST 500)
endif()

# Benchmark: 1 vs 2 ranks on the largest scene and on copies of the kidney
# with ten times its tets; JSON in the build tree.
add_test(NAME hss.paraview.bench COMMAND ${hss_pv_driver} bench ${hss_pv_common}
  --scene largest --out "${CMAKE_BINARY_DIR}/bench_paraview_mpi.json")
set_tests_properties(hss.paraview.bench PROPERTIES
  FIXTURES_REQUIRED "HSSData;HSSParaView" RESOURCE_LOCK hss_mpi
  LABELS "paraview;python;benchmark" TIMEOUT 900 COST 500)
