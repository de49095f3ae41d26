if(TARGET mesoshock)
  mesoshock_add_test(cli_run_test SOURCES run_cli_test.cpp scene_balance_test.cpp
    LIBS mesoshock_engine LABELS cli)
  add_dependencies(cli_run_test mesoshock)
endif()
