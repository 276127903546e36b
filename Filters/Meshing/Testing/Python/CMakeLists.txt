add_test(NAME hssFiltersMeshing.Python.Pipeline
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/TestMeshingPipeline.py")
set_tests_properties(hssFiltersMeshing.Python.Pipeline PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/lib/python3/dist-packages"
  LABELS python
  FAIL_REGULAR_EXPRESSION "(\n|^)ERROR: ;ERR\\|")
