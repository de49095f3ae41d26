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

# The fields file read back by meshio and h5py (Debian's python3-meshio, python3-h5py) and, when
# ParaView's pvbatch is on the machine (not installed by deploy/bootstrap.sh: ~830 MB), by
# ParaView's own reader under xvfb-run, label paraview.
find_program(MESOSHOCK_PYTHON3_OUTPUT python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(MESOSHOCK_PVBATCH pvbatch)
find_program(MESOSHOCK_XVFB_RUN xvfb-run)
if(MESOSHOCK_PYTHON3_OUTPUT AND TARGET mesoshock)
  add_test(NAME output.fields_readers
    COMMAND ${MESOSHOCK_PYTHON3_OUTPUT} ${CMAKE_CURRENT_SOURCE_DIR}/fields_readers_test.py
            --mesoshock $<TARGET_FILE:mesoshock>)
  set_tests_properties(output.fields_readers PROPERTIES LABELS unit TIMEOUT 120)
  if(MESOSHOCK_PVBATCH AND MESOSHOCK_XVFB_RUN)
    add_test(NAME output.fields_paraview
      COMMAND ${MESOSHOCK_PYTHON3_OUTPUT} ${CMAKE_CURRENT_SOURCE_DIR}/fields_readers_test.py
              --mesoshock $<TARGET_FILE:mesoshock>
              FieldsReadersTest.test_paraview_shows_the_field_in_the_xy_plane)
    set_tests_properties(output.fields_paraview PROPERTIES LABELS paraview TIMEOUT 300
                         ENVIRONMENT MESOSHOCK_PVBATCH=${MESOSHOCK_PVBATCH})
  endif()
endif()
if(MESOSHOCK_PYTHON3_OUTPUT AND TARGET mesoshock)
  add_test(NAME output.python_docs
    COMMAND ${MESOSHOCK_PYTHON3_OUTPUT} ${CMAKE_CURRENT_SOURCE_DIR}/python_docs_test.py
            --mesoshock $<TARGET_FILE:mesoshock> --doc ${PROJECT_SOURCE_DIR}/docs/python.md)
  set_tests_properties(output.python_docs PROPERTIES LABELS unit TIMEOUT 120)
endif()

# The regime map's PNG: each point's colour at the pixel the chart's axes give it.
mesoshock_add_test(output_regime_map_figure_test SOURCES regime_map_figure_test.cpp
                   LIBS mesoshock_engine PNG::PNG PkgConfig::CAIRO LABELS unit)
target_include_directories(output_regime_map_figure_test PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
