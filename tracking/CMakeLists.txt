find_package(dlib REQUIRED)

th_module(tracking
	SOURCES
		aam_fitter.cpp
		alternating_ic.cpp
		annotated_frames.cpp
		appearance_model.cpp
		async_face_detector.cpp
		contact_sheet.cpp
		corpus_tracking.cpp
		eye_closure.cpp
		face_detector.cpp
		framing_check.cpp
		face_model.cpp
		face_tracker.cpp
		face_trajectory.cpp
		fit_border.cpp
		fit_features.cpp
		frame_labelling.cpp
		frame_selection.cpp
		image_pyramid.cpp
		labelling_folder.cpp
		landmark_predictor.cpp
		map_project_out_ic.cpp
		markup_mapping.cpp
		parameter_track.cpp
		pca.cpp
		piecewise_affine_warp.cpp
		project_out_ic.cpp
		robust_project_out_ic.cpp
		shape_model.cpp
		similarity_transform.cpp
		training_set.cpp
		tracking_evaluation.cpp
		triangulation.cpp
	PUBLIC_DEPS th::capture th::platform Eigen3::Eigen ${OpenCV_LIBS}
	PRIVATE_DEPS dlib::dlib)
