# Warning flags for the project's own targets (not applied to dependencies).
# No -march=native: Debian's PCL is built for generic x86-64 and Eigen alignment
# assumptions must match it (see docs/reference.md section 8).
function(pretouch_set_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                           -Wno-deprecated-declarations)
  endif()
endfunction()
