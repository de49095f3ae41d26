# The Debian package as it is shipped: built with cpack from this build tree, unpacked with
# dpkg-deb into a scratch root, and the packaged server, client, unit and backup script run
# from there. deploy.package builds and unpacks (a fixture the others require); deploy.unit
# checks the systemd unit; deploy.server runs the server and client end to end;
# deploy.manifests checks the Dockerfile and the Kubernetes manifest (which cannot run here).
if(NOT TARGET mesoshock-server OR NOT TARGET mesoshock)
  return()
endif()
find_program(MESOSHOCK_BASH bash REQUIRED)
set(MESOSHOCK_CPACK ${CMAKE_CPACK_COMMAND})
find_program(MESOSHOCK_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT MESOSHOCK_PYTHON3)
  find_program(MESOSHOCK_PYTHON3 python3 REQUIRED)
endif()

set(script ${CMAKE_CURRENT_SOURCE_DIR}/deploy_test.sh)
set(work ${CMAKE_CURRENT_BINARY_DIR}/work)
set(env
    "MESOSHOCK_TEST_BUILD_DIR=${PROJECT_BINARY_DIR}"
    "MESOSHOCK_TEST_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "MESOSHOCK_TEST_WORK=${work}"
    "MESOSHOCK_TEST_VERSION=${PROJECT_VERSION}"
    "MESOSHOCK_TEST_CPACK=${MESOSHOCK_CPACK}"
    "MESOSHOCK_TEST_PYTHON=${MESOSHOCK_PYTHON3}")

# cpack first builds every target that is not up to date (its "preinstall" step), so on a
# fresh tree this test includes the build: hence the long timeout.
add_test(NAME deploy.package COMMAND ${MESOSHOCK_BASH} ${script} package)
set_tests_properties(deploy.package PROPERTIES
  LABELS deploy TIMEOUT 900 ENVIRONMENT "${env}" FIXTURES_SETUP deploy_package
  RUN_SERIAL TRUE)

add_test(NAME deploy.unit COMMAND ${MESOSHOCK_BASH} ${script} unit)
set_tests_properties(deploy.unit PROPERTIES
  LABELS deploy TIMEOUT 120 ENVIRONMENT "${env}" FIXTURES_REQUIRED deploy_package
  SKIP_RETURN_CODE 77)

add_test(NAME deploy.server COMMAND ${MESOSHOCK_BASH} ${script} server)
set_tests_properties(deploy.server PROPERTIES
  LABELS deploy TIMEOUT 300 ENVIRONMENT "${env}" FIXTURES_REQUIRED deploy_package)

add_test(NAME deploy.manifests COMMAND ${MESOSHOCK_BASH} ${script} manifests)
set_tests_properties(deploy.manifests PROPERTIES
  LABELS deploy TIMEOUT 60 ENVIRONMENT "${env}" FIXTURES_REQUIRED deploy_package
  SKIP_RETURN_CODE 77)
