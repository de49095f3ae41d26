# Materials, EOS, strength and shock theory; the theory CLI commands.
mesoshock_add_test(materials_units_test SOURCES units_test.cpp LIBS mesoshock_engine LABELS unit)
mesoshock_add_test(materials_material_test SOURCES material_test.cpp LIBS mesoshock_engine
                   LABELS unit)
mesoshock_add_test(materials_eos_test SOURCES eos_test.cpp LIBS mesoshock_engine LABELS unit)
mesoshock_add_test(materials_strength_test SOURCES strength_test.cpp LIBS mesoshock_engine
                   LABELS unit)
mesoshock_add_test(materials_theory_test SOURCES theory_test.cpp LIBS mesoshock_engine
                   LABELS unit)
if(TARGET mesoshock)
  mesoshock_add_test(materials_theory_cli_test SOURCES theory_cli_test.cpp
                     LIBS nlohmann_json::nlohmann_json LABELS unit)
  add_dependencies(materials_theory_cli_test mesoshock)
endif()
mesoshock_add_test(materials_porous_hugoniot_test SOURCES porous_hugoniot_test.cpp
                   LIBS mesoshock_engine LABELS unit)

# The EOS / strength-model contract: the model reads the material's own EOS (melt energy,
# temperature), one isentrope per slot, a gas with strength rejected.
mesoshock_add_test(materials_strength_eos_contract_test SOURCES strength_eos_contract_test.cpp
                   LIBS mesoshock_engine LABELS unit)
target_include_directories(materials_strength_eos_contract_test
                           PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
