# scripts/convergence.py (docs/accuracy.md) at a tiny cost, and its figure (drawn by
# `mesoshock plot --chart`).
find_program(MESOSHOCK_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT MESOSHOCK_PYTHON3)
  find_program(MESOSHOCK_PYTHON3 python3 REQUIRED)
endif()

if(TARGET mesoshock)
  add_test(NAME accuracy.error_figure
    COMMAND ${MESOSHOCK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/error_figure_test.py
            --scripts ${PROJECT_SOURCE_DIR}/scripts --mesoshock $<TARGET_FILE:mesoshock>
            --results ${PROJECT_SOURCE_DIR}/docs/accuracy-results.json)
  set_tests_properties(accuracy.error_figure PROPERTIES LABELS accuracy TIMEOUT 120)
endif()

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
