# Warnings are errors, for the project's own code only (targets call th_warnings()).
function(th_warnings target)
	target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror -Wshadow
			       -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused
			       -Woverloaded-virtual -Wdouble-promotion
			       -Wformat=2 -Wimplicit-fallthrough)
endfunction()

# One library per module: th_module(NAME SOURCES... DEPS ...)
function(th_module name)
	cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
	add_library(th_${name} STATIC ${ARG_SOURCES})
	add_library(th::${name} ALIAS th_${name})
	target_include_directories(th_${name} PUBLIC ${PROJECT_SOURCE_DIR})
	target_link_libraries(th_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
	th_warnings(th_${name})
endfunction()
