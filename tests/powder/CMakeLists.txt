mesoshock_add_test(powder_test SOURCES powder_test.cpp LIBS mesoshock_engine LABELS powder TIMEOUT 900)

# The spec's one table of limits and defaults, read by the engine's checks (no run).
mesoshock_add_test(spec_limits_test SOURCES spec_limits_test.cpp LIBS mesoshock_engine
                   LABELS unit)
