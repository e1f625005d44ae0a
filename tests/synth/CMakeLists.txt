th_test(synth_speech_test
	SOURCES
		cmu_dict_test.cpp
		espeak_tts_test.cpp
		phone_set_test.cpp
		speakable_words_test.cpp
		text_words_test.cpp
	LIBS th::synth th::platform)
# Synthesis (Section 5): smoothing, time warp, unit selection by Eq. (3), the
# synthesiser and its baselines, on small codebooks built from hand-made takes
# and the tracking tests' procedural face model.
th_test(synthesis_test
	SOURCES
		smoothing_spline_test.cpp
		time_warp_test.cpp
		trajectory_metrics_test.cpp
		unit_selection_test.cpp
		synthesiser_test.cpp
		incremental_synthesiser_test.cpp
		evaluation_test.cpp
		lip_closure_test.cpp
		take_curve_test.cpp
		synthesis_fixture.cpp
		${CMAKE_CURRENT_SOURCE_DIR}/../tracking/synthetic_face.cpp
	LIBS th::synth th::tracking th::capture th::platform ${OpenCV_LIBS})
target_include_directories(synthesis_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform
			   ${CMAKE_CURRENT_SOURCE_DIR}/../tracking)
# The codebook (Sections 4, 4.1, 4.2): Hermite curves, the similarity matrix
# (Eqs. 1-2) and codebooks built from hand-made takes with the tracking tests'
# procedural face model.
th_test(codebook_test
	SOURCES
		hermite_trajectory_test.cpp
		similarity_matrix_test.cpp
		codebook_test.cpp
		${CMAKE_CURRENT_SOURCE_DIR}/../tracking/synthetic_face.cpp
	LIBS th_test_support th::synth th::tracking th::capture th::platform ${OpenCV_LIBS})
target_include_directories(codebook_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform
			   ${CMAKE_CURRENT_SOURCE_DIR}/../tracking)
# The forced aligner (pocketsphinx) on committed fixture takes against their
# espeak-ng ground truth, and the boundary comparison behind `eval align`.
th_test(forced_aligner_test
	SOURCES
		forced_aligner_test.cpp
		alignment_error_test.cpp
		alignment_evaluation_test.cpp
		corpus_alignment_test.cpp
		phone_recognizer_test.cpp
	LIBS th_test_support th::synth th::capture th::platform)
target_include_directories(forced_aligner_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform)
# The recogniser adapted to the speaker: sphinxtrain's bw and map_adapt on the
# fixture's takes 1-10, scored on takes 11-12.
th_test(speaker_adaptation_test
	SOURCES speaker_adaptation_test.cpp
	LIBS th_test_support th::synth th::capture th::platform)
target_include_directories(speaker_adaptation_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform)
