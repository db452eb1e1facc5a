find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per module keeps rebuilds small; each test case is its own CTest test.
function(headstart_test name)
  add_executable(${name} ${ARGN})
  headstart_target_settings(${name})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE headstart GTest::gtest GTest::gtest_main GTest::gmock fmt::fmt
                                        Boost::boost)
  target_compile_definitions(${name} PRIVATE
    HEADSTART_CLI="$<TARGET_FILE:headstart_cli>"
    HEADSTART_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

headstart_test(test_geometry test_geometry.cpp)
headstart_test(test_instance test_instance.cpp)
headstart_test(test_io test_io.cpp)
headstart_test(test_planner test_planner.cpp)
headstart_test(test_generator test_generator.cpp)
headstart_test(test_schedule test_schedule.cpp)
headstart_test(test_hardening test_hardening.cpp)
headstart_test(test_milp test_milp.cpp)
headstart_test(test_bench test_bench.cpp)
add_dependencies(test_bench headstart_cli)
headstart_test(test_cli test_cli.cpp)
add_dependencies(test_cli headstart_cli)
if(HEADSTART_WITH_TORCH)
  headstart_test(test_learn test_learn.cpp)
  target_link_libraries(test_learn PRIVATE ${TORCH_LIBRARIES})
endif()
