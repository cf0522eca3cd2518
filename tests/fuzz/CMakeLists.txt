# libFuzzer harnesses (TESSERA_FUZZ=ON, clang): one fuzz_<name> executable per harness, the
# harness bodies shared with the unit tests (tests/unit/fuzz_regressions_test.cpp).
set(TESSERA_FUZZ_HARNESSES scene ply partial control tev image checkpoint)
# TESSERA_FUZZ_SOURCES: every harness body and the table, for the unit tests.
set(TESSERA_FUZZ_SOURCES ${CMAKE_CURRENT_LIST_DIR}/fuzz_util.cpp
    ${CMAKE_CURRENT_LIST_DIR}/fuzz_table.cpp)
foreach(h ${TESSERA_FUZZ_HARNESSES})
    list(APPEND TESSERA_FUZZ_SOURCES ${CMAKE_CURRENT_LIST_DIR}/fuzz_${h}.cpp)
endforeach()

# Included by tests/ (for TESSERA_FUZZ_SOURCES) and, in fuzz builds, by the top level, which
# defines the targets (the generated-table source properties live in that directory).
if(TESSERA_FUZZ AND CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
    # The readers without the sampler and the commands (a quarter less to compile with ASan);
    # those two folders form a second library that only the checkpoint harness links.
    set(fuzz_lib_sources ${TESSERA_LIB_SOURCES})
    list(FILTER fuzz_lib_sources EXCLUDE REGEX "/src/(render|app)/")
    set(fuzz_app_sources ${TESSERA_LIB_SOURCES})
    list(FILTER fuzz_app_sources INCLUDE REGEX "/src/(render|app)/")
    add_library(tessera_fuzz_lib STATIC ${fuzz_lib_sources}
        ${CMAKE_BINARY_DIR}/generated/tessera_tables.inc ${TESSERA_RGB_TABLES})
    target_include_directories(tessera_fuzz_lib PUBLIC ${CMAKE_SOURCE_DIR}/src
        ${CMAKE_BINARY_DIR}/generated)
    target_compile_definitions(tessera_fuzz_lib PUBLIC TESSERA_VERSION="${PROJECT_VERSION}")
    target_link_libraries(tessera_fuzz_lib PUBLIC tessera_options Threads::Threads embree
        OpenEXR::OpenEXR PkgConfig::OIIO CLI11::CLI11 fmt::fmt)
    add_library(tessera_fuzz_app STATIC ${fuzz_app_sources})
    target_link_libraries(tessera_fuzz_app PUBLIC tessera_fuzz_lib)
    foreach(h ${TESSERA_FUZZ_HARNESSES})
        add_executable(fuzz_${h} ${CMAKE_CURRENT_LIST_DIR}/fuzz_main.cpp
            ${CMAKE_CURRENT_LIST_DIR}/fuzz_util.cpp ${CMAKE_CURRENT_LIST_DIR}/fuzz_${h}.cpp)
        target_compile_definitions(fuzz_${h} PRIVATE TESSERA_FUZZ_HARNESS=fuzz_${h})
        target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
        # The two ipc harnesses compile their one source file (they build in seconds).
        if(h STREQUAL "control" OR h STREQUAL "tev")
            set(ipc_file control_queue)
            if(h STREQUAL "tev")
                set(ipc_file tev_client)
            endif()
            target_sources(fuzz_${h} PRIVATE ${CMAKE_SOURCE_DIR}/src/ipc/${ipc_file}.cpp)
            target_include_directories(fuzz_${h} PRIVATE ${CMAKE_SOURCE_DIR}/src)
            target_link_libraries(fuzz_${h} PRIVATE tessera_options Threads::Threads)
        elseif(h STREQUAL "checkpoint")
            target_link_libraries(fuzz_${h} PRIVATE tessera_fuzz_app)
        else()
            target_compile_definitions(fuzz_${h} PRIVATE TESSERA_FUZZ_OIIO)
            target_link_libraries(fuzz_${h} PRIVATE tessera_fuzz_lib)
        endif()
    endforeach()
    add_custom_target(fuzz_all)
    list(TRANSFORM TESSERA_FUZZ_HARNESSES PREPEND fuzz_ OUTPUT_VARIABLE fuzz_targets)
    add_dependencies(fuzz_all ${fuzz_targets})
endif()
