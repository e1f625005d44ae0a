th_test(capture_test
	SOURCES
		corpus_test.cpp
		corpus_check_test.cpp
		sources_test.cpp
		jpeg_header_test.cpp
		mjpeg_decoder_test.cpp
	LIBS th::capture th::platform)
target_include_directories(capture_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform)
