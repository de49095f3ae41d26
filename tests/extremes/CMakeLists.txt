mesoshock_add_test(extremes_test SOURCES extremes_test.cpp LIBS mesoshock_engine LABELS extremes TIMEOUT 3600)
