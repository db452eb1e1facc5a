find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per module keeps rebuilds small; each test case is its own CTest test.
function(headstart_test name)
  add_executable(${name} ${ARGN} ${CMAKE_CURRENT_SOURCE_DIR}/scratch_cleanup.cpp)
  headstart_target_settings(${name})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE headstart GTest::gtest GTest::gtest_main GTest::gmock fmt::fmt
                                        Boost::boost)
  target_compile_definitions(${name} PRIVATE
    HEADSTART_CLI="$<TARGET_FILE:headstart_cli>"
    HEADSTART_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  if(HEADSTART_SANITIZE)
    # The sanitizer run repeats the numerical property tests over fewer seeds (test::seeds).
    target_compile_definitions(${name} PRIVATE HEADSTART_TEST_UNDER_SANITIZER=1)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

headstart_test(test_geometry test_geometry.cpp)
headstart_test(test_options test_options.cpp)
headstart_test(test_instance test_instance.cpp)
headstart_test(test_io test_io.cpp)
headstart_test(test_import test_import.cpp)
headstart_test(test_planner test_planner.cpp)
headstart_test(test_generator test_generator.cpp)
headstart_test(test_schedule test_schedule.cpp)
headstart_test(test_hardening test_hardening.cpp)
headstart_test(test_search test_search.cpp)
if(HEADSTART_WITH_TORCH)
  target_compile_definitions(test_search PRIVATE HEADSTART_TEST_LEARNED=1)
endif()
headstart_test(test_parallel_lns test_parallel_lns.cpp)
headstart_test(test_methods test_methods.cpp)
if(HEADSTART_WITH_TORCH)
  target_compile_definitions(test_methods PRIVATE HEADSTART_TEST_LEARNED=1)
endif()
headstart_test(test_milp test_milp.cpp)
headstart_test(test_highs test_highs.cpp)
headstart_test(test_cpsat test_cpsat.cpp)
headstart_test(test_bench test_bench.cpp)
add_dependencies(test_bench headstart_cli)
headstart_test(test_pages test_pages.cpp)
add_dependencies(test_pages headstart_cli)
target_link_libraries(test_pages PRIVATE PkgConfig::CAIRO)  # reads the screenshots back
headstart_test(test_cli test_cli.cpp)
add_dependencies(test_cli headstart_cli)
# GCC 12 flags std::regex's own internals (std::function moved in its automaton) as maybe
# uninitialized at -O2 with the sanitizers, a false positive that -Werror would make fatal;
# test_cli parses the result line with std::regex.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(test_cli PRIVATE -Wno-maybe-uninitialized)
endif()
if(HEADSTART_WITH_TORCH)
  target_compile_definitions(test_cli PRIVATE HEADSTART_TEST_LEARNED=1)
endif()
if(HEADSTART_WITH_TORCH)
  headstart_test(test_learn test_learn.cpp)
  target_link_libraries(test_learn PRIVATE ${TORCH_LIBRARIES})
  headstart_test(test_hoods test_hoods.cpp)
endif()

# The installed package from a user's own CMake project (examples/cpp). Not under the
# sanitizers: the example is built without them.
if(NOT HEADSTART_SANITIZE)
  add_test(NAME installed_package
           COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DSOURCE=${CMAKE_SOURCE_DIR}
                   -DWORK=${CMAKE_BINARY_DIR}/installed-package-test
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/installed_package.cmake)
  set_tests_properties(installed_package PROPERTIES TIMEOUT 600
                       PASS_REGULAR_EXPRESSION "validator: feasible")
endif()

# The floors of docs/architecture.md: no header includes one of a higher floor.
add_test(NAME layers COMMAND sh ${CMAKE_SOURCE_DIR}/scripts/check-layers.sh)
