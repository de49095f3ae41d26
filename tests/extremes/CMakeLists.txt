mesoshock_add_test(extremes_test SOURCES extremes_test.cpp LIBS mesoshock_engine LABELS extremes TIMEOUT 3600)
mesoshock_add_test(scale_extremes_test SOURCES scale_extremes_test.cpp LIBS mesoshock_engine LABELS extremes TIMEOUT 600)
