add_test(NAME HSS::FiltersCollisionPython-TestHSSCollisionDetection
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/TestHSSCollisionDetection.py")
set_tests_properties(HSS::FiltersCollisionPython-TestHSSCollisionDetection PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/lib/python3/dist-packages"
  LABELS "python")
