# libFuzzer targets (clang only): configure with -DHEADSTART_FUZZ=ON and clang++-14.
function(headstart_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE headstart)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

headstart_fuzzer(fuzz_instance)
headstart_fuzzer(fuzz_schedule)
headstart_fuzzer(fuzz_engine)
headstart_fuzzer(fuzz_runs)
