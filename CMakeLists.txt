# Tessera: one build for the renderer library, the `tessera` executable and the test suites.
cmake_minimum_required(VERSION 3.25)
project(tessera VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TESSERA_BUILD_TESTS "Build the unit and golden test suites" ON)
option(TESSERA_BUILD_BENCHMARKS "Build micro benchmarks (Google Benchmark)" OFF)
set(TESSERA_SANITIZE "" CACHE STRING "Sanitizer build: address, thread, undefined or address,undefined")

# Warnings and sanitizers live on one INTERFACE target that every Tessera target links.
add_library(tessera_options INTERFACE)
# -ffp-contract=off: a*b+c is never fused behind our back (GCC fuses by default in C++ wherever
# the target has FMA: -march=native, or a function with target("fma")), so every build computes
# the same floats; FMAs are written out where they are meant (std::fma).
target_compile_options(tessera_options INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter
    -fno-math-errno -ffp-contract=off)
# The Sanitize build type (scripts/setup.sh's default with TESSERA_SANITIZE): -O1 -g1. Line tables
# are all a sanitizer report needs, and they compile fast: ASan+UBSan of scene_builder.cpp takes
# 35 s of CPU at RelWithDebInfo's -O2 -g and 14.5 s at -O1 -g1 (gcc 12, measured), and the
# sanitizer builds are most of the CI time. Release sanitizer builds get -g1 too.
set(CMAKE_CXX_FLAGS_SANITIZE "-O1 -g1 -DNDEBUG" CACHE STRING "C++ flags of the Sanitize build type")
if(TESSERA_SANITIZE)
    target_compile_options(tessera_options INTERFACE -fsanitize=${TESSERA_SANITIZE} -fno-omit-frame-pointer
        $<$<CONFIG:Release,MinSizeRel>:-g1>)
    target_link_options(tessera_options INTERFACE -fsanitize=${TESSERA_SANITIZE})
endif()
# Speed options (issue 13; README "Benchmarks"): both off by default, so the default build is
# portable. With -ffp-contract=off (above) a native build computes the same floats as the
# portable one; only the instructions differ.
option(TESSERA_NATIVE "Tune for the build machine's CPU (-march=native), as pbrt-v4 builds by default" OFF)
if(TESSERA_NATIVE)
    target_compile_options(tessera_options INTERFACE -march=native)
endif()
option(TESSERA_LTO "Link-time optimisation of Tessera's own code" OFF)
if(TESSERA_LTO)
    set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
endif()
# libFuzzer harnesses (tests/fuzz, scripts/fuzz): clang only; every Tessera target gets coverage
# instrumentation, ASan and UBSan (UB aborts, so the fuzzer reports it).
option(TESSERA_FUZZ "Build the libFuzzer harnesses (clang; ASan + UBSan)" OFF)
if(TESSERA_FUZZ)
    target_compile_options(tessera_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
        -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
    target_link_options(tessera_options INTERFACE -fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(embree 3 REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(PNG REQUIRED)  # PNG previews without OpenImageIO
# Debian's OpenImageIO CMake config names a missing OpenCV include dir; pkg-config works.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

# Data tables (CIE CMFs, illuminants, optical constants) are compiled in from the CSV copies in
# data/ so the binary needs no data files at run time.
include(cmake/EmbedTables.cmake)
tessera_embed_tables(${CMAKE_BINARY_DIR}/generated/tessera_tables.inc
    cie_xyz_1931 ${CMAKE_SOURCE_DIR}/data/cie/CIE_xyz_1931_2deg.csv
    cie_d65 ${CMAKE_SOURCE_DIR}/data/cie/CIE_std_illum_D65.csv
    cie_a ${CMAKE_SOURCE_DIR}/data/cie/CIE_std_illum_A_1nm.csv
    cie_d50 ${CMAKE_SOURCE_DIR}/data/cie/CIE_std_illum_D50.csv
    cornell_reflectance ${CMAKE_SOURCE_DIR}/data/cornell_box/cornell_box_reflectance.csv
    glass_bk7 ${CMAKE_SOURCE_DIR}/data/optics/glass_BK7_eta_pbrt_v4.csv
    metal_ag ${CMAKE_SOURCE_DIR}/data/optics/metal_Ag_eta_k.csv
    metal_al ${CMAKE_SOURCE_DIR}/data/optics/metal_Al_eta_k.csv
    metal_au ${CMAKE_SOURCE_DIR}/data/optics/metal_Au_eta_k.csv
    metal_cu ${CMAKE_SOURCE_DIR}/data/optics/metal_Cu_eta_k.csv
    illum_aces_d60 ${CMAKE_SOURCE_DIR}/data/color/illum_aces_d60.csv)

# RGB → spectrum coefficient tables of the four colour spaces (pbrt-v4's Jakob–Hanika tables,
# 9.4 MB each), generated at build time (11–24 s of CPU each; see the generator's header) and
# embedded by src/spectral/rgb_spectrum_table.cpp. The generator does not link tessera_options:
# sanitizer build directories run it optimised and uninstrumented.
add_executable(make_rgb_spectrum_table ${CMAKE_SOURCE_DIR}/tools/make_rgb_spectrum_table.cpp)
target_compile_options(make_rgb_spectrum_table PRIVATE -O3 -ffp-contract=off -fno-math-errno)
target_link_libraries(make_rgb_spectrum_table PRIVATE Threads::Threads)
set(TESSERA_RGB_TABLE_DIR ${CMAKE_BINARY_DIR}/generated/rgb_spectrum)
set(TESSERA_RGB_TABLE_INPUTS ${CMAKE_SOURCE_DIR}/data/color/rgb2spec_spaces.csv
    ${CMAKE_SOURCE_DIR}/data/cie/CIE_xyz_1931_2deg.csv ${CMAKE_SOURCE_DIR}/data/cie/CIE_std_illum_D65.csv
    ${CMAKE_SOURCE_DIR}/data/color/rgb2spec_aces_d60.csv)
set(TESSERA_RGB_TABLES "")
foreach(space srgb dci-p3 rec2020 aces2065-1)
    set(out ${TESSERA_RGB_TABLE_DIR}/${space}.bin)
    # arguments: spaces.csv <space> cmf.csv d65.csv aces_d60.csv <out>
    set(inputs ${TESSERA_RGB_TABLE_INPUTS})
    list(INSERT inputs 1 ${space})
    add_custom_command(OUTPUT ${out} ${out}.inc
        COMMAND ${CMAKE_COMMAND} -E make_directory ${TESSERA_RGB_TABLE_DIR}
        COMMAND make_rgb_spectrum_table ${inputs} ${out}
        DEPENDS make_rgb_spectrum_table ${TESSERA_RGB_TABLE_INPUTS}
        COMMENT "Generating the ${space} RGB-to-spectrum table"
        VERBATIM)
    list(APPEND TESSERA_RGB_TABLES ${out} ${out}.inc)
endforeach()
# -ffp-contract=off: the lookup's exact float fused multiply-add emulation needs uncontracted
# double arithmetic.
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/spectral/rgb_spectrum_table.cpp PROPERTIES
    OBJECT_DEPENDS "${TESSERA_RGB_TABLES}" COMPILE_OPTIONS -ffp-contract=off
    COMPILE_DEFINITIONS "TESSERA_RGB_TABLE_DIR=\"${TESSERA_RGB_TABLE_DIR}\"")

file(GLOB_RECURSE TESSERA_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(FILTER TESSERA_LIB_SOURCES EXCLUDE REGEX ".*/src/app/main\\.cpp$")
# OpenImageIO lives only in libtessera_oiio.so, which src/oiio/oiio_loader.cpp dlopen()s on the
# first image read or write that needs it: Debian's OpenImageIO maps ~250 libraries (0.9 s and
# 125 MiB at start-up, measured), so tessera links only OpenEXR (EXR) and libpng (PNG previews).
list(FILTER TESSERA_LIB_SOURCES EXCLUDE REGEX ".*/src/oiio/oiio_module\\.cpp$")
add_library(tessera_oiio MODULE ${CMAKE_SOURCE_DIR}/src/oiio/oiio_module.cpp)
target_include_directories(tessera_oiio PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(tessera_oiio PRIVATE tessera_options PkgConfig::OIIO)
set_target_properties(tessera_oiio PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
    CXX_VISIBILITY_PRESET hidden)
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/oiio/oiio_loader.cpp PROPERTIES
    COMPILE_DEFINITIONS "TESSERA_OIIO_MODULE_BUILD_PATH=\"$<TARGET_FILE:tessera_oiio>\"")
add_library(tessera_lib STATIC ${TESSERA_LIB_SOURCES} ${CMAKE_BINARY_DIR}/generated/tessera_tables.inc
    ${TESSERA_RGB_TABLES})
target_include_directories(tessera_lib PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(tessera_lib PUBLIC TESSERA_VERSION="${PROJECT_VERSION}")
target_link_libraries(tessera_lib PUBLIC tessera_options Threads::Threads embree OpenEXR::OpenEXR
    PNG::PNG CLI11::CLI11 fmt::fmt ${CMAKE_DL_LIBS})
# The partial files' XXH3 checksum through libxxhash's runtime dispatch (AVX-512 / AVX2 / SSE2,
# chosen on the running CPU; the header-only code is SSE2 without -march), where the library and
# its x86 dispatch header are there; else the header-only code. With the add's vector clones it
# took a 64-partial merge's CPU from ~1.3 s to ~0.45 s here (README "Scale").
find_library(XXHASH_LIBRARY xxhash)
find_file(XXHASH_DISPATCH_HEADER xxh_x86dispatch.h)
if(XXHASH_LIBRARY AND XXHASH_DISPATCH_HEADER AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
    target_link_libraries(tessera_lib PRIVATE ${XXHASH_LIBRARY})
    set_source_files_properties(src/film/partial_file.cpp PROPERTIES
        COMPILE_DEFINITIONS TESSERA_XXH_DISPATCH=1)
endif()
add_dependencies(tessera_lib tessera_oiio)
# NanoVDB (header-only, Debian's libnanovdb-dev) for the "nanovdb" medium; without it that medium
# type is a SceneError saying this build lacks NanoVDB.
find_path(NANOVDB_INCLUDE_DIR nanovdb/NanoVDB.h)
if(NANOVDB_INCLUDE_DIR)
    target_include_directories(tessera_lib SYSTEM PUBLIC ${NANOVDB_INCLUDE_DIR})
    target_compile_definitions(tessera_lib PUBLIC TESSERA_HAVE_NANOVDB=1)
else()
    message(STATUS "NanoVDB headers not found: the \"nanovdb\" medium is disabled")
endif()

add_executable(tessera ${CMAKE_SOURCE_DIR}/src/app/main.cpp)
target_link_libraries(tessera PRIVATE tessera_lib)

# Micro benchmarks (Google Benchmark): tests/bench/<folder>_<file>_bench.cpp, one binary each.
if(TESSERA_BUILD_BENCHMARKS)
    find_package(benchmark REQUIRED)
    file(GLOB TESSERA_BENCHES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/bench/*_bench.cpp)
    foreach(src ${TESSERA_BENCHES})
        get_filename_component(name ${src} NAME_WE)
        add_executable(tessera_${name} ${src})
        target_link_libraries(tessera_${name} PRIVATE tessera_lib benchmark::benchmark)
    endforeach()
endif()

if(TESSERA_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(TESSERA_FUZZ)
    include(${CMAKE_SOURCE_DIR}/tests/fuzz/CMakeLists.txt)
endif()
