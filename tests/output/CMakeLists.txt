# Output files: HDF5 + XDMF written and read back with the HDF5 C API; figures read back with libpng.
mesoshock_add_test(output_hdf5_test SOURCES hdf5_test.cpp LIBS mesoshock_engine LABELS unit)
target_include_directories(output_hdf5_test PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(output_hdf5_test PRIVATE ${HDF5_C_LIBRARIES})
mesoshock_add_test(output_hdf5_read_test SOURCES hdf5_read_test.cpp LIBS mesoshock_engine
                   LABELS unit)
target_include_directories(output_hdf5_read_test PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(output_hdf5_read_test PRIVATE ${HDF5_C_LIBRARIES})
# Figures: read back with libpng; the test also draws a map alone through the internal canvas
# (engine/src/output) to know where its cells landed.
mesoshock_add_test(output_figures_test SOURCES figures_test.cpp LIBS mesoshock_engine PNG::PNG
                   PkgConfig::CAIRO LABELS unit)
target_include_directories(output_figures_test PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
