# libFuzzer harnesses for the readers of untrusted files (docs/hardening.md). Each writes the
# input to a file in /dev/shm and reads it with the same function a stage uses: a crash, a
# sanitizer report or an exception other than InputError is a finding.
function(semap_add_fuzzer name)
  add_executable(${name} ${name}.cpp fuzz_support.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()
semap_add_fuzzer(fuzz_pcd semap_common)
semap_add_fuzzer(fuzz_hdf5 semap_common)
semap_add_fuzzer(fuzz_config semap_common)
semap_add_fuzzer(fuzz_urdf semap_simulate)
semap_add_fuzzer(fuzz_pcd_header semap_common)
semap_add_fuzzer(fuzz_bag semap_import)
