mesoshock_add_test(powder_test SOURCES powder_test.cpp LIBS mesoshock_engine LABELS powder TIMEOUT 900)
