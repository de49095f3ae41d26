# extremes_test.cpp: the corners that keep it within a few minutes on 2 cores carry the label
# `extremes` (in the default set); the rest of its grid, the instantiations named Long/...,
# the label `extremes-long`.
add_executable(extremes_test extremes_test.cpp)
target_link_libraries(extremes_test PRIVATE mesoshock_engine GTest::gtest_main mesoshock_warnings)
gtest_discover_tests(extremes_test DISCOVERY_TIMEOUT 60 TEST_FILTER "-Long/*"
  PROPERTIES LABELS extremes TIMEOUT 3600)
gtest_discover_tests(extremes_test DISCOVERY_TIMEOUT 60 TEST_FILTER "Long/*"
  PROPERTIES LABELS extremes-long TIMEOUT 3600)
