th_test(platform_formats_test
	SOURCES
		htk_label_test.cpp
		landmarks_csv_test.cpp
		pts_test.cpp
		frames_csv_test.cpp
		wav_test.cpp
		text_fields_test.cpp
	LIBS th::platform PkgConfig::SNDFILE)

th_test(platform_subprocess_test
	SOURCES
		subprocess_test.cpp
	LIBS th::platform)

th_test(platform_array_file_test
	SOURCES
		array_file_test.cpp
	LIBS th::platform)

th_test(platform_correlation_test
	SOURCES
		correlation_test.cpp
	LIBS th::platform)

th_test(platform_file_test
	SOURCES
		file_test.cpp
		output_set_test.cpp
		scoped_directory_test.cpp
	LIBS th::platform)

th_test(platform_bounded_queue_test
	SOURCES
		bounded_queue_test.cpp
	LIBS th::platform
	LABELS threads)

th_test(platform_write_faults_test
	SOURCES
		write_faults_test.cpp
	LIBS th_test_support th::platform)

th_test(platform_huge_claims_test
	SOURCES
		huge_claims_test.cpp
	LIBS th_test_support th::platform)
