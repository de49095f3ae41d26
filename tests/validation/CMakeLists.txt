mesoshock_add_test(validation_test SOURCES validation_test.cpp LIBS mesoshock_engine LABELS validation TIMEOUT 3600)
