# The native engines that scripts/install-deps.sh unpacks from pinned PyPI wheels
# (deps/engines.txt) into deps/engines/: HiGHS (highsbox) and OR-Tools' CP-SAT (ortools). Each
# runs in a worker process of its own (src/workers/), so that a crash inside an engine is an
# error naming it, and OR-Tools' own protobuf and abseil never meet this process's libraries.
# An engine that is not there is left out with a message; the build goes on.
set(HEADSTART_ENGINES_DIR "${CMAKE_CURRENT_SOURCE_DIR}/deps/engines" CACHE PATH
    "Where scripts/install-deps.sh unpacked the native engines (deps/engines.txt)")
set(HEADSTART_ENGINE_LIBDIR "${CMAKE_INSTALL_LIBDIR}/headstart")
set(HEADSTART_ENGINE_EXECDIR "${CMAKE_INSTALL_LIBEXECDIR}/headstart")
file(RELATIVE_PATH _hs_exec_to_lib "/${HEADSTART_ENGINE_EXECDIR}" "/${HEADSTART_ENGINE_LIBDIR}")

# The workers take none of the sanitizers (the engines' libraries are not instrumented, and
# their own allocations at exit are theirs), only the warnings.
function(headstart_worker_settings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(HEADSTART_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/engines)
endfunction()

set(_hs_highs "${HEADSTART_ENGINES_DIR}/highs")
set(HEADSTART_HIGHS_WORKER "")
if(EXISTS "${_hs_highs}/include/highs/interfaces/highs_c_api.h" AND EXISTS "${_hs_highs}/lib/libhighs.so")
  add_library(headstart_highs_native SHARED IMPORTED)
  set_target_properties(headstart_highs_native PROPERTIES
    IMPORTED_LOCATION "${_hs_highs}/lib/libhighs.so"
    IMPORTED_SONAME "libhighs.so"
    INTERFACE_INCLUDE_DIRECTORIES "${_hs_highs}/include/highs;${_hs_highs}/include")
  add_executable(headstart_highs_worker src/workers/highs_worker.cpp)
  set_target_properties(headstart_highs_worker PROPERTIES OUTPUT_NAME headstart-highs
    BUILD_RPATH "${_hs_highs}/lib;$ORIGIN" INSTALL_RPATH "$ORIGIN/${_hs_exec_to_lib}")
  headstart_worker_settings(headstart_highs_worker)
  target_link_libraries(headstart_highs_worker PRIVATE headstart_highs_native nlohmann_json::nlohmann_json)
  set(HEADSTART_HIGHS_WORKER "$<TARGET_FILE:headstart_highs_worker>")
  install(TARGETS headstart_highs_worker RUNTIME DESTINATION ${HEADSTART_ENGINE_EXECDIR})
  install(FILES "${_hs_highs}/lib/libhighs.so" DESTINATION ${HEADSTART_ENGINE_LIBDIR})
  file(READ "${_hs_highs}/.pinned" _hs_pin)
  string(STRIP "${_hs_pin}" _hs_pin)
  string(REGEX REPLACE " .*" "" _hs_pin "${_hs_pin}")
  message(STATUS "headstart: HiGHS on (${_hs_pin}, ${_hs_highs})")
else()
  message(STATUS "headstart: HiGHS off: ${_hs_highs} has no libhighs.so (run scripts/install-deps.sh; deps/engines.txt names the wheel)")
endif()

set(_hs_ortools "${HEADSTART_ENGINES_DIR}/ortools")
set(HEADSTART_CPSAT_WORKER "")
set(HEADSTART_ORTOOLS_LIBRARY "")
if(EXISTS "${_hs_ortools}/ortools/.libs/libortools.so.9")
  add_executable(headstart_cpsat_worker src/workers/cpsat_worker.cpp)
  set_target_properties(headstart_cpsat_worker PROPERTIES OUTPUT_NAME headstart-cpsat)
  headstart_worker_settings(headstart_cpsat_worker)
  target_link_libraries(headstart_cpsat_worker PRIVATE ${CMAKE_DL_LIBS} Threads::Threads)
  # The library it loads: the build's copy, else the installed one beside the worker.
  file(READ "${_hs_ortools}/.pinned" _hs_pin)
  string(REGEX MATCH "ortools==([0-9.]+)" _hs_pin "${_hs_pin}")
  target_compile_definitions(headstart_cpsat_worker PRIVATE
    "HEADSTART_ORTOOLS_VERSION=\"${CMAKE_MATCH_1}\""
    "HEADSTART_ORTOOLS_BUILD=\"${_hs_ortools}/ortools/.libs/libortools.so.9\""
    "HEADSTART_ORTOOLS_INSTALL=\"${CMAKE_INSTALL_FULL_LIBDIR}/headstart/ortools/ortools/.libs/libortools.so.9\"")
  set(HEADSTART_CPSAT_WORKER "$<TARGET_FILE:headstart_cpsat_worker>")
  install(TARGETS headstart_cpsat_worker RUNTIME DESTINATION ${HEADSTART_ENGINE_EXECDIR})
  install(DIRECTORY "${_hs_ortools}/ortools" "${_hs_ortools}/ortools.libs"
          DESTINATION ${HEADSTART_ENGINE_LIBDIR}/ortools)
  message(STATUS "headstart: CP-SAT on (${_hs_ortools})")
else()
  message(STATUS "headstart: CP-SAT off: ${_hs_ortools} has no ortools/.libs/libortools.so.9 (run scripts/install-deps.sh; deps/engines.txt names the wheel)")
endif()
