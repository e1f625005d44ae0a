# Speech (phone set, pronunciations, espeak-ng TTS front end), and later the
# codebook, similarity and unit selection of the synthesiser.
th_module(synth
	SOURCES
		speech/cmu_dict.cpp
		speech/espeak_tts.cpp
		speech/phone_set.cpp
	PUBLIC_DEPS th::tracking th::platform
	PRIVATE_DEPS espeak_ng::espeak_ng)
