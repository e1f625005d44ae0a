# The live process's building blocks: filters, blendshapes, sinks, statistics.
th_module(live
	SOURCES
		blendshapes.cpp
		face_easing.cpp
		json_lines_sink.cpp
		live_stats.cpp
		one_euro_filter.cpp
		vmc_sender.cpp
	PUBLIC_DEPS th::tracking th::platform)
