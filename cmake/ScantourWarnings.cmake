# Warnings for scantour's own targets only (third-party headers come in as SYSTEM).
function(scantour_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
  # GCC 12 reports false -Wrestrict positives inside std::string concatenation (GCC bug 105329)
  # and false -Wmaybe-uninitialized ones inside std::variant at -O2.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict -Wno-maybe-uninitialized)
  endif()
  if(SCANTOUR_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
