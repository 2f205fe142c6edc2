find_package(GTest REQUIRED)
include(GoogleTest)

# Physics: closed-form checks of each law, energy and period, time step, genesis, determinism.
add_executable(test_physics test_laws.cpp test_dynamics.cpp test_genesis.cpp test_metrics.cpp
               test_clumps.cpp test_loop.cpp test_flaws.cpp
               test_flat_joint.cpp test_thread_governor.cpp test_work_split.cpp test_envelope.cpp test_esys_mapping.cpp
               test_calibration.cpp test_anisotropy.cpp)
target_link_libraries(test_physics PRIVATE bpm2d_lab GTest::gtest_main)
# The measurement definitions on synthetic curves whose answers are known (crack initiation,
# crack damage and its spread over estimators) are verification checks too.
gtest_discover_tests(test_physics DISCOVERY_TIMEOUT 60 TEST_FILTER "-Metrics.*:CrackDamageSpread.*"
                     PROPERTIES LABELS "unit")
gtest_discover_tests(test_physics DISCOVERY_TIMEOUT 60 TEST_FILTER "Metrics.*:CrackDamageSpread.*"
                     PROPERTIES LABELS "verification")

# A World's bytes for checkpoints: restored, it goes on bit for bit; bad bytes are refused.
add_executable(test_checkpoint test_checkpoint.cpp)
target_link_libraries(test_checkpoint PRIVATE bpm2d_app GTest::gtest_main)
gtest_discover_tests(test_checkpoint DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")

# Closed-form checks in a World: stability limit, local damping, the lattice, the cantilever, and
# the smooth joint (along the plane's normal, its strengths, friction and sliding, energy).
add_executable(test_verification test_verification.cpp test_smooth_joint.cpp test_brazilian.cpp test_biaxial.cpp)
target_link_libraries(test_verification PRIVATE bpm2d_app GTest::gtest_main)
gtest_discover_tests(test_verification DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "verification")

# Scenario files, the command line and the whole chain end to end.
add_executable(test_app test_scenario.cpp test_end_to_end.cpp test_study.cpp test_capture.cpp test_loop_run.cpp
                        test_interrupt.cpp test_bad_input.cpp test_huge_pages.cpp ../src/app/huge_pages.cpp)
target_link_libraries(test_app PRIVATE bpm2d_app GTest::gtest_main)
target_compile_definitions(test_app PRIVATE BPM2D_TEST_BINARY="$<TARGET_FILE:bpm2d>")
add_dependencies(test_app bpm2d)
gtest_discover_tests(test_app DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "e2e")

# Determinism across 1, 2 and 3 threads on the parallel path. Run alone (ctest -j2 would put a
# second test beside its 2- and 3-thread runs), with threads that sleep rather than spin at the
# step's barriers: 3 threads on 2 cores would otherwise spin away the core the third one needs.
add_executable(test_determinism test_determinism.cpp)
target_link_libraries(test_determinism PRIVATE bpm2d_app GTest::gtest_main)
gtest_discover_tests(test_determinism DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS "determinism" RUN_SERIAL TRUE ENVIRONMENT "OMP_WAIT_POLICY=passive")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()

# The house style: clang-format over src/ and tests/ changes nothing (tests/check_format.sh).
add_test(NAME Format.TheTreeIsInTheHouseStyle COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh)
set_tests_properties(Format.TheTreeIsInTheHouseStyle PROPERTIES LABELS "unit")
# The house's sizes: no file over 600 lines, no function over 120, schema tables aside
# (tests/check_sizes.sh, which also prints src/app's share of the source).
add_test(NAME House.NoFileOrFunctionOverItsSize COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_sizes.sh)
set_tests_properties(House.NoFileOrFunctionOverItsSize PROPERTIES LABELS "unit")

# Larger than one machine: the same specimen exported to ESyS-Particle and run there under MPI
# (two workers), its modulus and peak against bpm2d's. Alone: ESyS's master process busy-waits.
add_executable(test_scaleout test_scaleout.cpp)
target_link_libraries(test_scaleout PRIVATE bpm2d_app GTest::gtest_main)
gtest_discover_tests(test_scaleout DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "scaleout" RUN_SERIAL TRUE)
