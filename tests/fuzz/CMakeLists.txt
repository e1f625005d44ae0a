# Fuzz targets, one per reader of outside input: LLVMFuzzerTestOneInput in
# <name>_fuzz.cpp. In the ordinary build each is linked with replay_main.cpp and
# replays its seeds (tests/fuzz/seeds/<name>, committed fixture files) and its
# committed crash reproducers (tests/fuzz/regressions/<name>) as a test. With
# TH_FUZZ=ON (clang) they link libFuzzer instead: bench/fuzz.sh runs them.

set(fixture_takes ${PROJECT_SOURCE_DIR}/fixtures/corpus/takes)

# th_fuzz(NAME LIBS ... SEEDS ...)
function(th_fuzz name)
	cmake_parse_arguments(ARG "" "" "LIBS;SEEDS" ${ARGN})
	set(target fuzz_${name})
	add_executable(${target} ${name}_fuzz.cpp)
	if(TH_FUZZ)
		target_link_options(${target} PRIVATE -fsanitize=fuzzer)
		add_dependencies(fuzz_targets ${target})
	else()
		target_link_libraries(${target} PRIVATE th_fuzz_replay)
	endif()
	target_link_libraries(${target} PRIVATE th_fuzz_input ${ARG_LIBS})
	th_warnings(${target})
	set(inputs ${ARG_SEEDS})
	foreach(dir seeds regressions)
		if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${name})
			list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${name})
		endif()
	endforeach()
	# For bench/fuzz.sh: the target's seed files and folders, one a line.
	string(REPLACE ";" "\n" lines "${inputs}")
	file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${name}.seeds "${lines}\n")
	if(NOT TH_FUZZ)
		add_test(NAME fuzz.${name}.replay COMMAND ${target} ${inputs})
	endif()
endfunction()

add_library(th_fuzz_input STATIC fuzz_input.cpp mesh_fixture_dir.cpp)
th_warnings(th_fuzz_input)
if(TH_FUZZ)
	add_custom_target(fuzz_targets)
else()
	add_library(th_fuzz_replay STATIC replay_main.cpp)
	th_warnings(th_fuzz_replay)
endif()

file(GLOB phone_labels ${fixture_takes}/*/phones.lab)
file(GLOB frame_tables ${fixture_takes}/*/frames.csv)
file(GLOB landmark_tables ${fixture_takes}/*/landmarks.csv)
file(GLOB take_audio ${fixture_takes}/*/audio.wav)
file(GLOB take_json ${fixture_takes}/*/take.json)

th_fuzz(htk_label LIBS th::platform SEEDS ${phone_labels})
th_fuzz(pts LIBS th::platform)
th_fuzz(frames_csv LIBS th::platform SEEDS ${frame_tables})
th_fuzz(landmarks_csv LIBS th::platform SEEDS ${landmark_tables})
th_fuzz(wav LIBS th::platform SEEDS ${take_audio})
th_fuzz(array_file LIBS th::platform)
th_fuzz(source_uri LIBS th::capture th::platform)
th_fuzz(take_json LIBS th::capture th::platform SEEDS ${take_json})
th_fuzz(corpus_json LIBS th::capture th::platform
	SEEDS ${PROJECT_SOURCE_DIR}/fixtures/corpus/corpus.json)
th_fuzz(jpeg_header LIBS th::capture th::platform)
th_fuzz(mjpeg_avi LIBS th::capture th::platform SEEDS ${fixture_takes}/s0001/video.avi)

th_fuzz(gltf LIBS th::render_mesh th::platform)
th_fuzz(obj LIBS th::render_mesh th::platform)
th_fuzz(avatar_sidecar LIBS th::render_mesh th::platform)
th_fuzz(transcript LIBS th::capture th::synth_text th::platform
	SEEDS ${PROJECT_SOURCE_DIR}/fixtures/sentences/sentences.txt)
th_fuzz(prompt_list LIBS th::capture th::platform
	SEEDS ${PROJECT_SOURCE_DIR}/fixtures/sentences/sentences.txt)
