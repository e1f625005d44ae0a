th_test(synth_speech_test
	SOURCES
		cmu_dict_test.cpp
		espeak_tts_test.cpp
		phone_set_test.cpp
	LIBS th::synth th::platform)
