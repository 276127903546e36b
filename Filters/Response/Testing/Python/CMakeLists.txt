add_test(NAME hss.response.CollisionResponsePython
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/TestHSSCollisionResponse.py")
set_tests_properties(hss.response.CollisionResponsePython PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/lib/python3/dist-packages"
  LABELS "python")
