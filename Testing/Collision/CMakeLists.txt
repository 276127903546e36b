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

# Every subcommand answers --help with its usage first (not an "unknown option").
foreach(cmd "data" "collide" "simulate" "devices" "device-monitor" "haptic-server"
    "bench;collision" "bench;response" "bench;haptic")
  string(REPLACE ";" "." name "${cmd}")
  add_test(NAME hss.cli.help.${name} COMMAND hss ${cmd} --help)
  set_tests_properties(hss.cli.help.${name} PROPERTIES PASS_REGULAR_EXPRESSION "^usage: hss ")
endforeach()
