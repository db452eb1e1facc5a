# Run at every build (not only at configure time): writes the commit the binaries are built
# from, "-dirty" when the tree has uncommitted changes, into OUT; the file is rewritten only
# when that changes, so a build without a new commit recompiles nothing.
execute_process(COMMAND git describe --always --dirty --abbrev=7
                WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE HEADSTART_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT HEADSTART_GIT_COMMIT)
  set(HEADSTART_GIT_COMMIT unknown)
endif()
configure_file(${SOURCE_DIR}/cmake/build_commit.cpp.in ${OUT} @ONLY)
