add_subdirectory(Cxx)
if(HSS_WRAP_PYTHON)
  add_subdirectory(Python)
endif()
