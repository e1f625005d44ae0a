th_test(live_test
	SOURCES
		alsa_playback_sink_test.cpp
		blendshapes_test.cpp
		face_easing_test.cpp
		json_lines_sink_test.cpp
		live_outputs_test.cpp
		live_stats_test.cpp
		one_euro_filter_test.cpp
		v4l2_output_test.cpp
		vmc_sender_test.cpp
	LIBS th::live th_fake_v4l2 th::fixture_face th::tracking th::platform ${OpenCV_LIBS}
		PkgConfig::LIBLO nlohmann_json::nlohmann_json
	LABELS threads)
# temp_dir.h is shared with the platform tests.
target_include_directories(live_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform)

# Its own executable: counting_allocator.cpp replaces the global operator new.
th_test(live_allocation_test
	SOURCES
		allocation_test.cpp
		counting_allocator.cpp
		${CMAKE_CURRENT_SOURCE_DIR}/../tracking/synthetic_face.cpp
	LIBS th::live th::tracking th_fake_v4l2 th::platform ${OpenCV_LIBS})
target_include_directories(live_allocation_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../tracking)

# The pipeline on the tracking tests' procedural face, through EGL (skips without).
th_test(live_pipeline_test
	SOURCES
		live_pipeline_test.cpp
		${CMAKE_CURRENT_SOURCE_DIR}/../tracking/synthetic_face.cpp
	LIBS th::live th::render th::tracking th::platform ${OpenCV_LIBS}
	LABELS threads)
target_include_directories(live_pipeline_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../tracking)

# The speech driver on a committed fixture take's sound, with a codebook of
# hand-made takes (the synthesis tests' fixture).
th_test(speech_driver_test
	SOURCES
		speech_driver_test.cpp
		${CMAKE_CURRENT_SOURCE_DIR}/../synth/synthesis_fixture.cpp
		${CMAKE_CURRENT_SOURCE_DIR}/../tracking/synthetic_face.cpp
	LIBS th::live th::synth th::tracking th::capture th::platform ${OpenCV_LIBS}
	LABELS threads)
target_include_directories(speech_driver_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../synth
			   ${CMAKE_CURRENT_SOURCE_DIR}/../tracking ${CMAKE_CURRENT_SOURCE_DIR}/../platform)

# The text drive: espeak-ng's voice and the driver, with the same codebook.
th_test(text_driver_test
	SOURCES
		text_driver_test.cpp
		${CMAKE_CURRENT_SOURCE_DIR}/../synth/synthesis_fixture.cpp
		${CMAKE_CURRENT_SOURCE_DIR}/../tracking/synthetic_face.cpp
	LIBS th::live th::synth th::tracking th::capture th::platform ${OpenCV_LIBS}
	LABELS threads)
target_include_directories(text_driver_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../synth
			   ${CMAKE_CURRENT_SOURCE_DIR}/../tracking ${CMAKE_CURRENT_SOURCE_DIR}/../platform)

# The MP4 sink's picture and sound, read back with libavformat/libavcodec.
pkg_check_modules(LIVE_TEST_AV REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale
		  libavutil)
th_test(live_mp4_test
	SOURCES
		mp4_sink_test.cpp
	LIBS th_test_support th::live th::render th::platform ${OpenCV_LIBS} PkgConfig::LIVE_TEST_AV)
target_include_directories(live_mp4_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform
			   ${CMAKE_CURRENT_SOURCE_DIR}/../render)

# `talkinghead live` end to end through the binary, on replayed fixture takes;
# Xlib to look at the --preview window under Xvfb.
find_package(X11 REQUIRED)
th_test(live_cli_test
	SOURCES
		live_cli_test.cpp
	LIBS th::synth th::render th::platform X11::X11 PkgConfig::LIBLO PkgConfig::LIVE_TEST_AV
		nlohmann_json::nlohmann_json)
target_include_directories(live_cli_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform
			   ${CMAKE_CURRENT_SOURCE_DIR}/../render)
target_compile_definitions(live_cli_test PRIVATE TH_TALKINGHEAD="$<TARGET_FILE:talkinghead>"
	TH_TAKE_DIFF="$<TARGET_FILE:take_diff>"
	TH_FAKE_CAMERA_PRELOAD="$<TARGET_FILE:th_fake_camera_preload>")
add_dependencies(live_cli_test talkinghead take_diff th_fake_camera_preload)

# Its own executable: counting_allocator.cpp replaces the global operator new.
th_test(live_pipeline_allocation_test
	SOURCES
		pipeline_allocation_test.cpp
		counting_allocator.cpp
		${CMAKE_CURRENT_SOURCE_DIR}/../tracking/synthetic_face.cpp
	LIBS th::live th::render th::tracking th::platform ${OpenCV_LIBS})
target_include_directories(live_pipeline_allocation_test
			   PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../tracking)
