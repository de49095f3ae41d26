mesoshock_add_test(extremes_test SOURCES extremes_test.cpp LIBS mesoshock_engine LABELS extremes TIMEOUT 3600)
mesoshock_add_test(scale_extremes_test SOURCES scale_extremes_test.cpp LIBS mesoshock_engine LABELS extremes TIMEOUT 600)
mesoshock_add_test(strength_extremes_test SOURCES strength_extremes_test.cpp LIBS mesoshock_engine LABELS extremes TIMEOUT 3600)
# The same file's 2000-cell slab alone: minutes on one core, so with the long runs.
mesoshock_add_test(strength_extremes_long_test SOURCES strength_extremes_test.cpp LIBS mesoshock_engine LABELS validation TIMEOUT 3600)
target_compile_definitions(strength_extremes_long_test PRIVATE MESOSHOCK_STRENGTH_EXTREMES_LONG=1)
