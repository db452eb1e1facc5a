# The installed CMake package works for a program of a user's own: install the build into a
# scratch prefix, build examples/cpp against it with find_package(headstart), and run it.
#   cmake -DBUILD=... -DSOURCE=... -DWORK=... -P installed_package.cmake
file(REMOVE_RECURSE "${WORK}")
foreach(step
    "install;${CMAKE_COMMAND};--install;${BUILD};--prefix;${WORK}/prefix"
    "configure;${CMAKE_COMMAND};-S;${SOURCE}/examples/cpp;-B;${WORK}/build;-DCMAKE_PREFIX_PATH=${WORK}/prefix;-DCMAKE_BUILD_TYPE=Release"
    "build;${CMAKE_COMMAND};--build;${WORK}/build"
    "run;${WORK}/build/watch_solve;3")
  list(POP_FRONT step name)
  execute_process(COMMAND ${step} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name} failed (${rc}):\n${out}\n${err}")
  endif()
endforeach()
message("${out}")
file(REMOVE_RECURSE "${WORK}")
