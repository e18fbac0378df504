# Flags for targets that run the Biot–Savart sums (rotorkit/numerics/biot_savart.hpp): `omp simd`
# reductions without OpenMP's runtime, sqrt inlined as an instruction (-fno-math-errno), and
# AVX2 + FMA when this machine has them (the CI machine is the same kind; checked in
# /proc/cpuinfo at configure time, so a build elsewhere falls back to the baseline ISA).
function(rotorkit_inflow_vector_flags target)
  target_compile_options(${target} PRIVATE -fopenmp-simd -fno-math-errno)
  if(EXISTS /proc/cpuinfo)
    file(READ /proc/cpuinfo _cpuinfo)
    if(_cpuinfo MATCHES " avx2" AND _cpuinfo MATCHES " fma")
      target_compile_options(${target} PRIVATE -mavx2 -mfma)
    endif()
  endif()
  # The tests' shared precompiled header is built without these flags (GCC refuses it with
  # -Winvalid-pch, an error under -Werror), so such a target compiles its headers itself.
  set_target_properties(${target} PROPERTIES DISABLE_PRECOMPILE_HEADERS ON)
  find_package(Threads REQUIRED)
  target_link_libraries(${target} PRIVATE Threads::Threads)
endfunction()
