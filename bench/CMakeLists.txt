# Benchmarks: built, never run as tests. Each prints its figures (Google Benchmark
# JSON with --benchmark_format=json) side by side with its baselines.
# docs/benchmarks.md says how to run them and what they measured.

# The FacemarkAAM baseline lives in OpenCV's contrib `face` module
# (libopencv-contrib-dev); only the benchmark needs it.
find_package(OpenCV 4.6 REQUIRED COMPONENTS face)

# tracking_bench: our tracker against FacemarkAAM and dlib on the FGNET franck video.
add_executable(tracking_bench tracking_bench.cpp)
target_link_libraries(tracking_bench PRIVATE th::tracking th::capture th::platform opencv_face
		      ${OpenCV_LIBS} CLI11::CLI11 nlohmann_json::nlohmann_json)
# The shared data is found beside the source tree when TH_DATA_DIR is not set.
target_compile_definitions(tracking_bench PRIVATE TH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
			   TH_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
th_warnings(tracking_bench)

# warp_bench: the fitter's hot path on a model trained from the synthetic talker.
add_executable(warp_bench warp_bench.cpp)
target_link_libraries(warp_bench PRIVATE th::tracking th::fixture_face th::platform ${OpenCV_LIBS}
		      benchmark::benchmark)
th_warnings(warp_bench)

# synth_bench: synthesis of the paper's test sentence as a multiple of real time
# (needs a codebook and model: --codebook/--model or TH_SYNTH_CODEBOOK/TH_SYNTH_MODEL).
add_executable(synth_bench synth_bench.cpp)
target_link_libraries(synth_bench PRIVATE th::synth th::tracking th::platform ${OpenCV_LIBS}
		      CLI11::CLI11 nlohmann_json::nlohmann_json)
th_warnings(synth_bench)

# render_bench: the avatar's texture upload, rendering and read-back at 640x480 on
# EGL (llvmpipe here), with and without the RBF deformation of a 10,000-vertex face.
add_executable(render_bench render_bench.cpp)
# The default avatar is bound to the fixture talker's face (tests/render/mesh_fixture.h).
target_link_libraries(render_bench PRIVATE th::render th::fixture_face th::platform opencv_core
		      opencv_imgproc benchmark::benchmark)
th_warnings(render_bench)

# deform_bench: the avatar's RBF deformation (Eqs. 4-5) of a ~10,000-vertex face
# per frame (target < 0.5 ms), its normals, and building the deformer.
add_executable(deform_bench deform_bench.cpp)
# The default avatar over the fixture talker's mean shape (tests/render/mesh_fixture.h).
target_link_libraries(deform_bench PRIVATE th::render th::fixture_face th::platform opencv_core
		      benchmark::benchmark)
th_warnings(deform_bench)

# capture_bench: the V4L2 capture thread's CPU per frame (640x480 MJPEG at 30 fps)
# through the fake device, which the capture tests build.
if(TARGET th_fake_v4l2)
	add_executable(capture_bench capture_bench.cpp)
	target_link_libraries(capture_bench PRIVATE th_fake_v4l2 th::capture th::platform
			      opencv_core opencv_imgproc)
	th_warnings(capture_bench)
endif()

# live_latency: the live pipeline's glass-to-glass latency, stage times and drops
# on a take replayed at several rates, the avatar at 640x480; and a memory soak.
add_executable(live_latency live_latency.cpp)
target_link_libraries(live_latency PRIVATE th::live th::render th::tracking th::capture
		      th::platform ${OpenCV_LIBS} CLI11::CLI11)
th_warnings(live_latency)
