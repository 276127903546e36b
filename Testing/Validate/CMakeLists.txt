# hss validate: the FEM refinement studies' JSON, exit code and errors.
if(NOT TARGET hss OR NOT TARGET HSS::FiltersDeformation)
  return()
endif()
# Sanitizer builds run 5-10x slower: the Hertz study is left to the C++ test
# there (hss.deformation.FemValidation).
set(hss_validate_light)
if(HSS_SANITIZE OR HSS_TSAN)
  set(hss_validate_light --light)
endif()
add_test(NAME hss.validate.quick
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/test_validate.py"
          --hss "$<TARGET_FILE:hss>" --work "${CMAKE_CURRENT_BINARY_DIR}/validate" ${hss_validate_light})
set_tests_properties(hss.validate.quick PROPERTIES TIMEOUT 600 COST 200) # started early under -j
# --png: the figures where the build has VTK's charts (rendering: under X),
# the named error where it has not (the sanitizer passes).
if("ChartsCore" IN_LIST hss_vtk_components AND TARGET VTK::ChartsCore AND TARGET VTK::ViewsContext2D
    AND TARGET VTK::RenderingContextOpenGL2)
  if(HSS_RENDERING_TESTS)
    add_test(NAME hss.validate.png
      COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/test_validate.py" --png render
              --hss "$<TARGET_FILE:hss>" --work "${CMAKE_CURRENT_BINARY_DIR}/validate-png")
    set_tests_properties(hss.validate.png PROPERTIES LABELS rendering TIMEOUT 300)
  endif()
else()
  add_test(NAME hss.validate.png_unavailable
    COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/test_validate.py" --png unavailable
            --hss "$<TARGET_FILE:hss>" --work "${CMAKE_CURRENT_BINARY_DIR}/validate-png")
  set_tests_properties(hss.validate.png_unavailable PROPERTIES TIMEOUT 300)
endif()
