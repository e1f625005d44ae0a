cmake_minimum_required(VERSION 3.25)
project(talkinghead VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
	set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(TH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TH_TSAN "Build with ThreadSanitizer (scripts/test.sh runs the suites labelled threads)"
       OFF)
option(TH_BUILD_TESTS "Build the test suites" ON)
option(TH_BUILD_BENCH "Build the benchmarks" ON)

include(cmake/warnings.cmake)
include(cmake/dependencies.cmake)

if(TH_SANITIZE)
	add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
			    -fno-omit-frame-pointer)
	add_link_options(-fsanitize=address,undefined)
endif()
# The fuzz build (bench/fuzz.sh): clang, every library instrumented for
# libFuzzer's coverage with AddressSanitizer and UBSan; the fuzz targets link
# libFuzzer (tests/fuzz).
option(TH_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(TH_FUZZ)
	if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
		message(FATAL_ERROR "TH_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
	endif()
	add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
			    -fno-sanitize-recover=all -fno-omit-frame-pointer)
	add_link_options(-fsanitize=address,undefined)
endif()
if(TH_TSAN)
	if(TH_SANITIZE)
		message(FATAL_ERROR "TH_TSAN and TH_SANITIZE cannot be combined: build them apart")
	endif()
	add_compile_options(-fsanitize=thread)
	add_link_options(-fsanitize=thread)
endif()

# Modules, lowest first. A module links only modules below it (see ARCHITECTURE.md);
# tests/layering checks that no source includes a module above its own.
add_subdirectory(platform)
add_subdirectory(capture)
add_subdirectory(tracking)
add_subdirectory(synth)
add_subdirectory(render)
add_subdirectory(live)
add_subdirectory(fixtures)
add_subdirectory(app)

if(TH_BUILD_TESTS)
	enable_testing()
	add_subdirectory(tests)
endif()
if(TH_BUILD_BENCH)
	add_subdirectory(bench)
endif()
