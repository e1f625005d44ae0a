th_test(live_test
	SOURCES
		blendshapes_test.cpp
		face_easing_test.cpp
		json_lines_sink_test.cpp
		live_stats_test.cpp
		one_euro_filter_test.cpp
		vmc_sender_test.cpp
	LIBS th::live th::fixture_face th::tracking th::platform ${OpenCV_LIBS}
		PkgConfig::LIBLO nlohmann_json::nlohmann_json)
# temp_dir.h is shared with the platform tests.
target_include_directories(live_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../platform)

# Its own executable: it replaces the global operator new to count allocations.
th_test(live_allocation_test
	SOURCES
		allocation_test.cpp
	LIBS th::live th::platform)
