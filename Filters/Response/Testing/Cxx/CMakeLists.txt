# Kernel tests (GTest): the force map, backtracking, responses, the stability sweep.
if(NOT TARGET GTest::gtest_main)
  find_package(GTest REQUIRED)
endif()
add_executable(hssForceMapTest TestForceMap.cxx)
target_link_libraries(hssForceMapTest PRIVATE hssForceMap HSS::FiltersResponse VTK::CommonCore
  VTK::TestingCore GTest::gtest_main)
add_test(NAME hss.response.ForceMap COMMAND hssForceMapTest)

add_executable(hssResponseTest TestResponse.cxx)
target_include_directories(hssResponseTest PRIVATE
  "${CMAKE_CURRENT_SOURCE_DIR}/../../../Deformation/Testing/Cxx")
target_link_libraries(hssResponseTest PRIVATE HSS::FiltersResponse HSS::FiltersDeformation
  HSS::FiltersCollision VTK::CommonCore GTest::gtest_main)
add_test(NAME hss.response.Response COMMAND hssResponseTest)

add_executable(hssCollisionResponseTest TestCollisionResponse.cxx)
target_include_directories(hssCollisionResponseTest PRIVATE
  "${CMAKE_CURRENT_SOURCE_DIR}/../../../Deformation/Testing/Cxx")
target_link_libraries(hssCollisionResponseTest PRIVATE HSS::FiltersResponse VTK::CommonCore
  VTK::CommonDataModel VTK::CommonExecutionModel VTK::TestingCore GTest::gtest_main)
add_test(NAME hss.response.CollisionResponse COMMAND hssCollisionResponseTest)

add_executable(hssPhysicsRunnerTest TestPhysicsRunner.cxx)
target_include_directories(hssPhysicsRunnerTest PRIVATE
  "${CMAKE_CURRENT_SOURCE_DIR}/../../../Deformation/Testing/Cxx")
target_link_libraries(hssPhysicsRunnerTest PRIVATE HSS::FiltersResponse VTK::CommonCore
  GTest::gtest_main)
add_test(NAME hss.response.PhysicsRunner COMMAND hssPhysicsRunnerTest)
set_tests_properties(hss.response.PhysicsRunner PROPERTIES LABELS threads)

add_executable(hssSceneFileTest TestSceneFile.cxx)
target_compile_definitions(hssSceneFileTest PRIVATE
  HSS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../../..")
target_link_libraries(hssSceneFileTest PRIVATE HSS::FiltersResponse GTest::gtest_main)
add_test(NAME hss.response.SceneFile COMMAND hssSceneFileTest)

# Fuzz test of the scene file loader (Testing/Fuzz/hssFuzz.h), 100k scenes
# (also under ASan+UBSan).
add_executable(hssSceneFuzz TestSceneFuzz.cxx)
target_include_directories(hssSceneFuzz PRIVATE "${PROJECT_SOURCE_DIR}/Testing/Fuzz")
target_compile_definitions(hssSceneFuzz PRIVATE
  HSS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../../..")
target_link_libraries(hssSceneFuzz PRIVATE HSS::FiltersResponse VTK::jsoncpp)
add_test(NAME hss.response.fuzz.Scene COMMAND hssSceneFuzz --iterations 100000)
set_tests_properties(hss.response.fuzz.Scene PROPERTIES LABELS fuzz TIMEOUT 300)
