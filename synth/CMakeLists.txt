# Speech (phone set, pronunciations, espeak-ng TTS front end), and later the
# codebook, similarity and unit selection of the synthesiser.
# pocketsphinx (the forced aligner's decoder) and libswresample (its 16 kHz input).
pkg_check_modules(POCKETSPHINX REQUIRED pocketsphinx)
# Debian 12's pocketsphinx.pc also names /usr/include/sphinxbase, which the
# multiarch sphinxbase package does not have (an imported target refuses it):
# keep the include folders that exist.
set(TH_POCKETSPHINX_INCLUDE_DIRS)
foreach(dir IN LISTS POCKETSPHINX_INCLUDE_DIRS)
	if(EXISTS ${dir})
		list(APPEND TH_POCKETSPHINX_INCLUDE_DIRS ${dir})
	endif()
endforeach()
add_library(th_pocketsphinx INTERFACE IMPORTED)
target_include_directories(th_pocketsphinx INTERFACE ${TH_POCKETSPHINX_INCLUDE_DIRS})
target_link_libraries(th_pocketsphinx INTERFACE ${POCKETSPHINX_LINK_LIBRARIES})
pkg_check_modules(SWRESAMPLE REQUIRED IMPORTED_TARGET libswresample libavutil)
# Text to words on its own: it needs nothing else, and the transcript fuzz
# target builds only this much of synth.
add_library(th_synth_text STATIC speech/text_words.cpp)
add_library(th::synth_text ALIAS th_synth_text)
target_include_directories(th_synth_text PUBLIC ${PROJECT_SOURCE_DIR})
th_warnings(th_synth_text)

th_module(synth
	SOURCES
		codebook.cpp
		codebook_file.cpp
		codebook_take.cpp
		evaluation.cpp
		hermite_trajectory.cpp
		incremental_synthesiser.cpp
		lip_closure.cpp
		live_speech_evaluation.cpp
		similarity_heat_map.cpp
		similarity_matrix.cpp
		smoothing_spline.cpp
		speech/alignment_error.cpp
		speech/alignment_evaluation.cpp
		speech/cmu_dict.cpp
		speech/corpus_alignment.cpp
		speech/espeak_tts.cpp
		speech/forced_aligner.cpp
		speech/phone_recognizer.cpp
		speech/recognition_evaluation.cpp
		speech/pocketsphinx_decoder.cpp
		speech/phone_set.cpp
		speech/speakable_words.cpp
		speech/speaker_adaptation.cpp
		synthesis_baselines.cpp
		synthesised_face.cpp
		synthesiser.cpp
		take_curve.cpp
		time_warp.cpp
		trajectory_metrics.cpp
		unit_selection.cpp
	PUBLIC_DEPS th::synth_text th::tracking th::capture th::platform
	PRIVATE_DEPS espeak_ng::espeak_ng th_pocketsphinx PkgConfig::SWRESAMPLE)
