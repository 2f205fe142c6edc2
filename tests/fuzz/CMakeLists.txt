# libFuzzer targets (tests/fuzz/run.sh builds them with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer; not part of the default build). Each reads one input kind and must
# refuse a bad one with its own error, never crash, hang or leak.
foreach(target fuzz_scenario fuzz_study_files fuzz_live_command fuzz_checkpoint fuzz_measured_curve)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE bpm2d_app)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# The checkpoint target's seed: a small World's bytes (run.sh writes it into the corpus).
add_executable(fuzz_seed_world make_seed.cpp)
target_link_libraries(fuzz_seed_world PRIVATE bpm2d_core)
