th_test(live_test
	SOURCES
		blendshapes_test.cpp
		one_euro_filter_test.cpp
		vmc_sender_test.cpp
	LIBS th::live th::fixture_face th::tracking th::platform ${OpenCV_LIBS}
		PkgConfig::LIBLO)
