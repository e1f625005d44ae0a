# The fake V4L2 camera (fake_v4l2_device.h), a library of its own so that other
# tests and tools can serve frames through it.
add_library(th_fake_v4l2 STATIC fake_v4l2_device.cpp)
target_include_directories(th_fake_v4l2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(th_fake_v4l2 PUBLIC th::capture opencv_core opencv_imgproc opencv_imgcodecs)
th_warnings(th_fake_v4l2)

th_test(capture_test
	SOURCES
		corpus_test.cpp
		corpus_check_test.cpp
		corpus_summary_test.cpp
		sources_test.cpp
		jpeg_header_test.cpp
		mjpeg_decoder_test.cpp
		frame_decoder_test.cpp
		v4l2_frame_source_test.cpp
		image_file_test.cpp
		take_list_test.cpp
		take_repair_test.cpp
		take_recorder_test.cpp
		speech_detector_test.cpp
		capture_tee_test.cpp
	LIBS th_fake_v4l2 th::capture th::platform PkgConfig::SNDFILE
	LABELS threads)

# Recording and registering takes on a full disk, and videos whose headers
# claim huge frames, in forked children under resource limits.
th_test(capture_limits_test
	SOURCES
		write_faults_test.cpp
		huge_claims_test.cpp
	LIBS th_test_support th::capture th::platform opencv_core opencv_imgproc)
target_include_directories(capture_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform)

# A sound card inside alsa-lib for the ALSA tests: alsa-lib loads it by path
# from the test's configuration and the test links it, so both share its clock.
add_library(alsa_test_card SHARED alsa_test_card.cpp)
target_compile_definitions(alsa_test_card PRIVATE PIC TH_ALSA_TEST_CARD="$<TARGET_FILE:alsa_test_card>")
target_link_libraries(alsa_test_card PRIVATE PkgConfig::ALSA)
th_warnings(alsa_test_card)
th_test(alsa_audio_source_test
	SOURCES alsa_audio_source_test.cpp
	LIBS th::capture th::platform alsa_test_card
	LABELS threads)
target_include_directories(alsa_audio_source_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform)
th_test(libcamera_frame_source_test
	SOURCES libcamera_frame_source_test.cpp
	LIBS th::capture th::platform PkgConfig::LIBCAMERA)

# Recordings imported as takes: the clips are written with render's MP4 writer
# (capture itself does not know render), a camera's MJPEG clip with libavformat.
pkg_check_modules(TAKE_IMPORT_TEST_AV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil)
th_test(take_import_test
	SOURCES take_import_test.cpp
	LIBS th::capture th::render th::platform opencv_core opencv_imgproc opencv_imgcodecs
		PkgConfig::TAKE_IMPORT_TEST_AV)
target_include_directories(take_import_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform)
