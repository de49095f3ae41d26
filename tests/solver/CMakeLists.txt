mesoshock_add_test(solver_verification_test
  SOURCES sod_test.cpp slab_test.cpp interface_test.cpp plic_test.cpp timestep_test.cpp
    remap_slots_test.cpp check_state_test.cpp row_balance_test.cpp diagnostics_test.cpp
    noh_balance_test.cpp
  LIBS mesoshock_engine LABELS solver)
target_include_directories(solver_verification_test PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)

# The fast paths against their general loops, bit for bit (Solver::set_fast_paths).
mesoshock_add_test(solver_fast_path_test SOURCES fast_path_test.cpp
  LIBS mesoshock_engine LABELS solver)
target_include_directories(solver_fast_path_test PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)

# The halo exchange: every boundary condition's ghost images, the piston's held nodes.
mesoshock_add_test(solver_halo_test SOURCES halo_test.cpp LIBS mesoshock_engine LABELS solver)
target_include_directories(solver_halo_test PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
