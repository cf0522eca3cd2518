# Golden (determinism, reference images) and statistical (analytic expectations) suites. Both
# render in-process through the same RenderJob the CLI uses; CLI-level checks run as scripts.
add_library(tessera_golden_util STATIC golden_util.cpp)
target_link_libraries(tessera_golden_util PUBLIC tessera_lib GTest::gtest)
target_compile_definitions(tessera_golden_util PUBLIC
    TESSERA_SOURCE_DIR="${CMAKE_SOURCE_DIR}" TESSERA_BINARY_DIR="${CMAKE_BINARY_DIR}")

add_executable(tessera_golden_tests determinism_test.cpp adaptive_test.cpp)
target_link_libraries(tessera_golden_tests PRIVATE tessera_golden_util GTest::gtest_main)
gtest_discover_tests(tessera_golden_tests PROPERTIES LABELS golden DISCOVERY_TIMEOUT 60)

# Curves and hair (references/scenes/hair-ball): the determinism matrix, crops, pixels, ranges.
add_executable(tessera_curves_golden_tests curves_test.cpp)
target_link_libraries(tessera_curves_golden_tests PRIVATE tessera_golden_util GTest::gtest_main)
gtest_discover_tests(tessera_curves_golden_tests PROPERTIES LABELS golden DISCOVERY_TIMEOUT 60)
# The hair white furnace through the renderer (stat).
add_executable(tessera_hair_stat_tests hair_furnace_test.cpp)
target_link_libraries(tessera_hair_stat_tests PRIVATE tessera_golden_util GTest::gtest_main)
gtest_discover_tests(tessera_hair_stat_tests PROPERTIES LABELS stat DISCOVERY_TIMEOUT 60)

add_executable(tessera_stat_tests analytic_test.cpp adaptive_stat_test.cpp)
target_link_libraries(tessera_stat_tests PRIVATE tessera_golden_util GTest::gtest_main)
gtest_discover_tests(tessera_stat_tests PROPERTIES LABELS stat DISCOVERY_TIMEOUT 60)

add_executable(tessera_media_stat_tests media_test.cpp)
target_link_libraries(tessera_media_stat_tests PRIVATE tessera_golden_util GTest::gtest_main)
gtest_discover_tests(tessera_media_stat_tests PROPERTIES LABELS stat DISCOVERY_TIMEOUT 60)
add_executable(tessera_media_golden_tests media_determinism_test.cpp)
target_link_libraries(tessera_media_golden_tests PRIVATE tessera_golden_util GTest::gtest_main)
gtest_discover_tests(tessera_media_golden_tests PROPERTIES LABELS golden DISCOVERY_TIMEOUT 60)

# End-to-end through the executable: crop/pixel/sample-range/merge equalities, exit codes.
add_test(NAME cli.render_merge_equalities
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:tessera>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli)
set_tests_properties(cli.render_merge_equalities PROPERTIES LABELS golden)

# Adaptive renders split by region (--crop -o NAME.tspart) and assembled equal the whole render.
add_test(NAME cli.adaptive_regions_assemble
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/adaptive_regions_test.sh $<TARGET_FILE:tessera>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/adaptive-regions)
set_tests_properties(cli.adaptive_regions_assemble PROPERTIES LABELS golden)

add_test(NAME golden.instancing_matches_flat
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/instancing_test.sh $<TARGET_FILE:tessera>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/instancing)
set_tests_properties(golden.instancing_matches_flat PROPERTIES LABELS golden)

add_test(NAME golden.bilinear_matches_triangles
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bilinear_test.sh $<TARGET_FILE:tessera>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/bilinear)
set_tests_properties(golden.bilinear_matches_triangles PROPERTIES LABELS golden)

# Reference images (references/scenes/*/reference*, made by scripts/update-references): hash of
# the CI render, z-test against reference mean + variance, its negative control, idiff.
add_executable(tessera_reference_tests reference_test.cpp)
target_link_libraries(tessera_reference_tests PRIVATE tessera_golden_util GTest::gtest_main)
gtest_discover_tests(tessera_reference_tests PROPERTIES LABELS golden DISCOVERY_TIMEOUT 60)

add_executable(tessera_convergence_tests convergence_test.cpp)
target_link_libraries(tessera_convergence_tests PRIVATE tessera_golden_util GTest::gtest_main)
gtest_discover_tests(tessera_convergence_tests PROPERTIES LABELS stat DISCOVERY_TIMEOUT 60)

# POV-Ray comparisons (tests/golden/pov/): export-pov + `povray` against the direct integrator.
add_executable(tessera_pov_tests pov/pov_test.cpp)
target_link_libraries(tessera_pov_tests PRIVATE tessera_golden_util GTest::gtest_main)
gtest_discover_tests(tessera_pov_tests PROPERTIES LABELS pov DISCOVERY_TIMEOUT 60)

# Watching and steering a render: tev live view (fake tev on loopback), tessera ctl, terminal
# keys under a pty, checkpoint/resume bit-identity.
add_test(NAME cli.control
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/control_test.sh $<TARGET_FILE:tessera>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/control)
# 300 s: it passes in ~40 s alone, but on 2 loaded cores a passing run took over 120 s.
set_tests_properties(cli.control PROPERTIES LABELS golden TIMEOUT 300)

# The flood tool of the hardening test: 10^5 `tessera ctl status` requests at a running render.
add_executable(tessera_ctl_flood ctl_flood.cpp)
target_link_libraries(tessera_ctl_flood PRIVATE tessera_lib)

# Hardening: resource refusals (memory, counts, out-of-domain parameters) before any sample,
# output paths checked before rendering, a failed final write saved elsewhere, kill -9 during
# the final write, the tessera ctl flood.
add_test(NAME cli.hardening
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hardening_test.sh $<TARGET_FILE:tessera>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/hardening
                 $<TARGET_FILE:tessera_ctl_flood>)
# RUN_SERIAL: its flood fills this user's control message queue for a few seconds, which would
# make concurrent users of the queue (cli.control, the IpcControl unit tests) see "queue full".
set_tests_properties(cli.hardening PROPERTIES LABELS "golden;cli" TIMEOUT 300 RUN_SERIAL TRUE)
