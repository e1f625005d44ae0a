# libavformat writes and reads MJPEG-in-AVI without re-encoding (OpenCV's
# VideoWriter cannot take a camera's JPEG bytes); libavcodec + libswscale decode
# MJPEG with proper error reports (see mjpeg_decoder.h). FFmpeg is already
# OpenCV's video backend, so this adds no new package. libswresample brings an
# imported recording's audio to the corpus rate (take_import.h).
pkg_check_modules(AVFORMAT REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil
	libswresample)
# libjpeg-turbo's TurboJPEG API decodes a camera's MJPEG on the consumer's thread
# straight into BGR (capture/frame_decoder.h).
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)

# alsa-lib for sound-card capture (libasound2-dev); global, for the tests' test card.
pkg_check_modules(ALSA REQUIRED IMPORTED_TARGET GLOBAL alsa)
# libcamera for cameras behind an ISP or the libcamera stack (libcamera-dev);
# its headers come in as system headers through the imported target.
pkg_check_modules(LIBCAMERA REQUIRED IMPORTED_TARGET GLOBAL libcamera)

th_module(capture
	SOURCES
		frame_source.cpp
		audio_source.cpp
		pace_clock.cpp
		paced_frame_source.cpp
		paced_audio_source.cpp
		file_frame_source.cpp
		file_audio_source.cpp
		take_frame_source.cpp
		take_audio_source.cpp
		source_factory.cpp
		jpeg_header.cpp
		mjpeg_avi_writer.cpp
		ffmpeg_util.cpp
		mjpeg_decoder.cpp
		video_packet_reader.cpp
		corpus.cpp
		take_rules.cpp
		speech_detector.cpp
		capture_tee.cpp
		record_session.cpp
		take_recorder.cpp
		take_repair.cpp
		take_writer.cpp
		corpus_check.cpp
		corpus_summary.cpp
		take_import.cpp
		take_list.cpp
		image_file.cpp
		frame_decoder.cpp
		v4l2_device.cpp
		v4l2_frame_source.cpp
		alsa_audio_source.cpp
		alsa_common.cpp
		alsa_playback.cpp
		libcamera_frame_source.cpp
	PUBLIC_DEPS th::platform opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio
	PRIVATE_DEPS PkgConfig::AVFORMAT PkgConfig::TURBOJPEG PkgConfig::ALSA PkgConfig::LIBCAMERA
		nlohmann_json::nlohmann_json)
