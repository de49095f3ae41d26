# The version header of the binaries (mesoshock_build_version target): the project version and
# the git commit of the source tree at configure time ("+dirty" when it has local changes;
# "unknown" outside a git checkout or without git, e.g. from a source tarball).
find_package(Git QUIET)
set(MESOSHOCK_BUILD_COMMIT "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE _mesoshock_commit OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE _mesoshock_git_rc ERROR_QUIET)
  if(_mesoshock_git_rc EQUAL 0 AND _mesoshock_commit)
    set(MESOSHOCK_BUILD_COMMIT "${_mesoshock_commit}")
    execute_process(COMMAND ${GIT_EXECUTABLE} status --porcelain --untracked-files=no
                    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                    OUTPUT_VARIABLE _mesoshock_dirty OUTPUT_STRIP_TRAILING_WHITESPACE
                    ERROR_QUIET)
    if(_mesoshock_dirty)
      string(APPEND MESOSHOCK_BUILD_COMMIT "+dirty")
    endif()
  endif()
endif()
configure_file(${PROJECT_SOURCE_DIR}/cmake/build_version.hpp.in
               ${PROJECT_BINARY_DIR}/generated/mesoshock/build_version.hpp @ONLY)
add_library(mesoshock_build_version INTERFACE)
target_include_directories(mesoshock_build_version INTERFACE ${PROJECT_BINARY_DIR}/generated)
