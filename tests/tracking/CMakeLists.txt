# The tracking module's unit tests: synthetic data only (a procedural face drawn
# with OpenCV); the real-data tests live elsewhere.
th_test(tracking_test
	SOURCES
		synthetic_face.cpp
		similarity_transform_test.cpp
		pca_test.cpp
		shape_model_test.cpp
		eye_closure_test.cpp
		fit_border_test.cpp
		fit_features_test.cpp
		triangulation_test.cpp
		piecewise_affine_warp_test.cpp
		appearance_model_test.cpp
		face_model_test.cpp
		fitter_test.cpp
		face_tracker_test.cpp
		face_detector_test.cpp
		framing_check_test.cpp
		face_trajectory_test.cpp
		frame_selection_test.cpp
		training_set_test.cpp
		parameter_track_test.cpp
		image_pyramid_test.cpp
		contact_sheet_test.cpp
		labelling_folder_test.cpp
		frame_labelling_test.cpp
		markup_mapping_test.cpp
		annotated_frames_test.cpp
		tracking_evaluation_test.cpp
	LIBS th_test_support th::tracking th::capture th::platform ${OpenCV_LIBS})
# temp_dir.h is shared with the platform tests.
target_include_directories(tracking_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform)

# The tracking that runs threads: the detector's side thread, and corpus tracking
# on a pool (also run under ThreadSanitizer).
th_test(tracking_threads_test
	SOURCES
		synthetic_face.cpp
		async_face_detector_test.cpp
		corpus_tracking_test.cpp
	LIBS th::tracking th::capture th::platform ${OpenCV_LIBS}
	LABELS threads)
target_include_directories(tracking_threads_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform)
