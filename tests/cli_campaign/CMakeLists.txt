if(TARGET mesoshock AND TARGET mesoshock-server)
  mesoshock_add_test(cli_campaign_test SOURCES campaign_cli_test.cpp LIBS mesoshock_engine
                     LABELS cli)
  add_dependencies(cli_campaign_test mesoshock mesoshock-server)
endif()
