add_executable(talkinghead
	main.cpp
	cli.cpp
	cmd_codebook.cpp
	cmd_corpus.cpp
	cmd_eval.cpp
	cmd_label.cpp
	cmd_track.cpp
	cmd_train.cpp
	cmd_fixture.cpp
	cmd_adapt_recogniser.cpp
	cmd_align.cpp
	cmd_eval_align.cpp
	cmd_eval_phones.cpp
	cmd_eval_live_speech.cpp
	cmd_synth.cpp
	cmd_eval_synth.cpp
	cmd_avatar.cpp
	cmd_render.cpp
	cmd_devices.cpp
	cmd_live.cpp
	cmd_record.cpp
	recording.cpp)
target_link_libraries(talkinghead PRIVATE th::fixtures th::live th::render th::synth th::tracking th::capture
		      th::platform CLI11::CLI11 ${OpenCV_LIBS})
target_include_directories(talkinghead PRIVATE ${PROJECT_SOURCE_DIR})
th_warnings(talkinghead)
install(TARGETS talkinghead)
