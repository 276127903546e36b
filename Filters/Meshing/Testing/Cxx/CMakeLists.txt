# C++ tests of HSS::FiltersMeshing (added with the behaviours).
