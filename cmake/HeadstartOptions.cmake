# Per-target warning and sanitizer settings (applied to every headstart target).
function(headstart_target_settings target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion -Wnon-virtual-dtor)
  if(HEADSTART_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(HEADSTART_FUZZ)
    # Coverage instrumentation for libFuzzer, plus the sanitizers that turn bugs into crashes.
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  endif()
  if(HEADSTART_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()
