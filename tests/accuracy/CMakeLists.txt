# scripts/convergence.py (docs/accuracy.md) at a tiny cost, and its PNG writer scripts/pngplot.py.
find_program(MESOSHOCK_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT MESOSHOCK_PYTHON3)
  find_program(MESOSHOCK_PYTHON3 python3 REQUIRED)
endif()

add_test(NAME accuracy.pngplot
  COMMAND ${MESOSHOCK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/pngplot_test.py
          --scripts ${PROJECT_SOURCE_DIR}/scripts --work ${CMAKE_CURRENT_BINARY_DIR}/pngplot)
set_tests_properties(accuracy.pngplot PROPERTIES LABELS accuracy TIMEOUT 60)

add_test(NAME accuracy.preset_trade
  COMMAND ${MESOSHOCK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/preset_trade_test.py
          --scripts ${PROJECT_SOURCE_DIR}/scripts)
set_tests_properties(accuracy.preset_trade PROPERTIES LABELS accuracy TIMEOUT 60)

if(TARGET mesoshock)
  add_test(NAME accuracy.smoke
    COMMAND ${MESOSHOCK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/smoke_check.py
            --scripts ${PROJECT_SOURCE_DIR}/scripts --mesoshock $<TARGET_FILE:mesoshock>
            --work ${CMAKE_CURRENT_BINARY_DIR}/smoke)
  set_tests_properties(accuracy.smoke PROPERTIES LABELS accuracy TIMEOUT 300)
endif()

add_test(NAME accuracy.seed_spread
  COMMAND ${MESOSHOCK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/seed_spread_test.py
          --scripts ${PROJECT_SOURCE_DIR}/scripts)
set_tests_properties(accuracy.seed_spread PROPERTIES LABELS accuracy TIMEOUT 60)

add_test(NAME accuracy.validation_report
  COMMAND ${MESOSHOCK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/validation_report_test.py
          --scripts ${PROJECT_SOURCE_DIR}/scripts)
set_tests_properties(accuracy.validation_report PROPERTIES LABELS accuracy TIMEOUT 60)
