include(GoogleTest)

# The suites that run threads of their own (label threads), which scripts/test.sh
# also runs under ThreadSanitizer: `cmake --build DIR --target thread_tests`
# builds just them and what they link.
add_custom_target(thread_tests)

# th_test(NAME SOURCES... LIBS ... [LABELS ...]): one GoogleTest executable, its
# tests registered with CTest. Tests find the source tree (committed fixtures) and
# the shared data through these definitions; real-data tests skip when the data
# is absent.
function(th_test name)
	cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
	add_executable(${name} ${ARG_SOURCES})
	target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
	target_compile_definitions(${name} PRIVATE TH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
				   TH_BINARY_DIR="${PROJECT_BINARY_DIR}")
	th_warnings(${name})
	set(properties TIMEOUT 600)
	if(ARG_LABELS)
		list(APPEND properties LABELS "${ARG_LABELS}")
	endif()
	if("threads" IN_LIST ARG_LABELS)
		add_dependencies(thread_tests ${name})
	endif()
	gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
			     PROPERTIES ${properties})
endfunction()

add_subdirectory(support)

foreach(dir platform capture tracking synth render live fixtures app fuzz)
	if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
		add_subdirectory(${dir})
	endif()
endforeach()

# Layering: no module includes a module above it (ARCHITECTURE.md).
add_test(NAME layering COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layering.sh ${PROJECT_SOURCE_DIR})

# Formatting: every C++ file follows the root .clang-format.
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
	add_test(NAME format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/format.sh ${PROJECT_SOURCE_DIR})
endif()
