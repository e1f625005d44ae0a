# The MP4 writer, checked by reading its files back with libavformat/libavcodec.
pkg_check_modules(RENDER_TEST_AV REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale
		  libavutil)
th_test(render_test
	SOURCES
		video_writer_test.cpp
	LIBS th::render th::platform opencv_core opencv_imgproc PkgConfig::RENDER_TEST_AV)
