th_test(live_test
	SOURCES
		one_euro_filter_test.cpp
	LIBS th::live th::platform)
