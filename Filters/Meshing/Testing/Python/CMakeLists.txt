# Python tests of HSS::FiltersMeshing.
