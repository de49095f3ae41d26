# Scene generation: packing, porosity, colouring, rasterisation.
mesoshock_add_test(scene_geometry_test SOURCES geometry_test.cpp LIBS mesoshock_engine LABELS unit)
mesoshock_add_test(scene_packing_test SOURCES packing_test.cpp LIBS mesoshock_engine LABELS unit)
mesoshock_add_test(scene_rasterise_test SOURCES rasterise_test.cpp LIBS mesoshock_engine
                   LABELS unit)
