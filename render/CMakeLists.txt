# Section 5.1: the 2.5D avatar (mesh, RBF deformation of Eqs. 4-5, dynamic face
# texture, offscreen OpenGL ES 3 through EGL) and video out (MP4: H.264 + AAC
# through FFmpeg's libraries).
# render knows platform, tracking's types and OpenCV, never synth (ARCHITECTURE.md).
pkg_check_modules(RENDER_AV REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
# EGL with Mesa's surfaceless platform (llvmpipe) or an EGL device, and GLES 3.
pkg_check_modules(RENDER_GL REQUIRED IMPORTED_TARGET egl glesv2)
find_package(glm REQUIRED)
# Debian ships tinygltf as a shared library (README.Debian), so no
# TINYGLTF_IMPLEMENTATION here.
find_package(TinyGLTF REQUIRED)

# The avatar mesh and its readers and writer, apart from the rest: they need
# no OpenGL, FFmpeg or tracking, so the fuzz targets of the mesh readers build
# only this much.
add_library(th_render_mesh STATIC avatar_mesh.cpp avatar_sidecar.cpp gltf_avatar.cpp obj_avatar.cpp)
add_library(th::render_mesh ALIAS th_render_mesh)
target_include_directories(th_render_mesh PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(th_render_mesh PUBLIC th::platform glm::glm
		      PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
th_warnings(th_render_mesh)

th_module(render
	SOURCES
		frame_outputs.cpp
		frame_sink.cpp
		video_writer.cpp
		avatar_binding.cpp
		rbf_deformer.cpp
		avatar_generator.cpp
		egl_context.cpp
		face_texture.cpp
		avatar_camera.cpp
		avatar_renderer.cpp
		seam_texcoords.cpp
		face_avatar.cpp
		avatar_video.cpp
	PUBLIC_DEPS th::render_mesh th::platform th::tracking opencv_core glm::glm
	PRIVATE_DEPS PkgConfig::RENDER_AV PkgConfig::RENDER_GL TinyGLTF::TinyGLTF
		nlohmann_json::nlohmann_json opencv_imgproc)
