# The MP4 writer, checked by reading its files back with libavformat/libavcodec.
pkg_check_modules(RENDER_TEST_AV REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale
		  libavutil)
th_test(render_test
	SOURCES
		video_writer_test.cpp
		frame_sink_test.cpp
	LIBS th_test_support th::render th::platform opencv_core opencv_imgproc
		PkgConfig::RENDER_TEST_AV)
target_include_directories(render_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform)

# The avatar mesh, its files, the model binding, RBF deformation and the default avatar.
th_test(render_mesh_test
	SOURCES
		avatar_mesh_test.cpp
		rbf_deformer_test.cpp
		avatar_generator_test.cpp
		avatar_camera_test.cpp
	LIBS th_test_support th::render th::tracking th::fixture_face th::platform opencv_core opencv_imgproc)
# temp_dir.h is shared with the platform tests.
target_include_directories(render_mesh_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform)

# Offscreen rendering on Mesa's surfaceless EGL (llvmpipe): context, texture, golden images.
th_test(render_gl_test
	SOURCES
		egl_context_test.cpp
		face_texture_test.cpp
		avatar_renderer_test.cpp
		face_avatar_test.cpp
		avatar_video_test.cpp
		${CMAKE_CURRENT_SOURCE_DIR}/../tracking/synthetic_face.cpp
	LIBS th::render th::tracking th::fixture_face th::platform opencv_core opencv_imgproc
		opencv_imgcodecs)
# The tracking tests' procedural face model drives the model-to-avatar test.
target_include_directories(render_gl_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../tracking)
