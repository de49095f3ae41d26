# Studies: the ensemble statistics and the transition finder (no engine runs).
mesoshock_add_test(study_statistics_test SOURCES statistics_test.cpp LIBS mesoshock_engine
                   LABELS unit)
mesoshock_add_test(study_transition_finder_test SOURCES transition_finder_test.cpp
                   LIBS mesoshock_engine LABELS unit)
