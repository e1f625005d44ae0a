th_module(platform
	SOURCES
		array_file.cpp
		clock.cpp
		correlation.cpp
		error.cpp
		file.cpp
		scoped_directory.cpp
		output_set.cpp
		json_limits.cpp
		log.cpp
		parallel.cpp
		text_fields.cpp
		htk_label.cpp
		subprocess.cpp
		landmarks_csv.cpp
		pts.cpp
		frames_csv.cpp
		wav.cpp
	PUBLIC_DEPS Threads::Threads nlohmann_json::nlohmann_json
	PRIVATE_DEPS PkgConfig::ZLIB PkgConfig::SNDFILE)
