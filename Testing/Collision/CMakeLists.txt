# hss collide and hss bench collision on the generated scenes.
if(NOT TARGET hss OR NOT TARGET HSS::FiltersCollision)
  return()
endif()
add_test(NAME hss.collide.scenes
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/test_collide_cli.py"
          --hss "$<TARGET_FILE:hss>" --data "${HSS_TEST_DATA_DIR}" --work "${CMAKE_CURRENT_BINARY_DIR}/collide")
set_tests_properties(hss.collide.scenes PROPERTIES FIXTURES_REQUIRED HSSData TIMEOUT 600)

add_test(NAME hss.bench.collision.quick
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/test_bench_collision.py"
          --hss "$<TARGET_FILE:hss>" --data "${HSS_TEST_DATA_DIR}" --out "${CMAKE_CURRENT_BINARY_DIR}/bench-collision.json")
set_tests_properties(hss.bench.collision.quick PROPERTIES FIXTURES_REQUIRED HSSData TIMEOUT 900
  LABELS "benchmark")
