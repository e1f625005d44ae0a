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
		sources_test.cpp
		jpeg_header_test.cpp
		mjpeg_decoder_test.cpp
		frame_decoder_test.cpp
		v4l2_frame_source_test.cpp
	LIBS th_fake_v4l2 th::capture th::platform)
target_include_directories(capture_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform)
