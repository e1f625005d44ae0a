# Xlib for the --preview window (libx11-dev): see preview_window.h for why not EGL.
find_package(X11 REQUIRED)

# The live process: its pipeline of stage threads, and its building blocks
# (filters, blendshapes, sinks, statistics); and the composer that joins
# synthesis and the avatar, which live knows both of.
th_module(live
	SOURCES
		alsa_playback_sink.cpp
		audio_block_times.cpp
		blendshapes.cpp
		codebook_grower.cpp
		face_easing.cpp
		frame_sinks.cpp
		json_lines_sink.cpp
		live_outputs.cpp
		live_pipeline.cpp
		live_stats.cpp
		mp4_sink.cpp
		one_euro_filter.cpp
		preview_window.cpp
		speech_driver.cpp
		spoken_text.cpp
		text_driver.cpp
		synthesis_composer.cpp
		v4l2_output.cpp
		vmc_sender.cpp
	PUBLIC_DEPS th::render th::synth th::tracking th::capture th::platform
	PRIVATE_DEPS X11::X11)
