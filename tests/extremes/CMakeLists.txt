# extremes_test.cpp: the corners that keep it within a few minutes on 2 cores carry the label
# `extremes` (in the default set); the rest of its grid, the instantiations named Long/...,
# the label `extremes-long`.
add_executable(extremes_test extremes_test.cpp)
target_link_libraries(extremes_test PRIVATE mesoshock_engine GTest::gtest_main mesoshock_warnings)
gtest_discover_tests(extremes_test DISCOVERY_TIMEOUT 60 TEST_FILTER "-Long/*"
  PROPERTIES LABELS extremes TIMEOUT 3600)
gtest_discover_tests(extremes_test DISCOVERY_TIMEOUT 60 TEST_FILTER "Long/*"
  PROPERTIES LABELS extremes-long TIMEOUT 3600)
mesoshock_add_test(scale_extremes_test SOURCES scale_extremes_test.cpp LIBS mesoshock_engine LABELS extremes TIMEOUT 600)
mesoshock_add_test(strength_extremes_test SOURCES strength_extremes_test.cpp LIBS mesoshock_engine LABELS extremes TIMEOUT 3600)
# The same file's 2000-cell slab alone: minutes on one core, so with the long runs.
mesoshock_add_test(strength_extremes_long_test SOURCES strength_extremes_test.cpp LIBS mesoshock_engine LABELS extremes-long TIMEOUT 3600)
target_compile_definitions(strength_extremes_long_test PRIVATE MESOSHOCK_STRENGTH_EXTREMES_LONG=1)
