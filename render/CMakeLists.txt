# Video out: MP4 (H.264 + AAC) through FFmpeg's libraries, for the synthesiser's
# output. EGL rendering, RBF deformation and the avatar follow with issue 5.
# render knows platform and OpenCV only (not synth: ARCHITECTURE.md).
pkg_check_modules(RENDER_AV REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)

th_module(render
	SOURCES
		video_writer.cpp
	PUBLIC_DEPS th::platform opencv_core
	PRIVATE_DEPS PkgConfig::RENDER_AV)
