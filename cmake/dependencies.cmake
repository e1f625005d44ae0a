# Every dependency is a Debian 12 package, installed by scripts/install-deps.sh and
# found here; nothing is vendored or downloaded.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)

# espeak-ng ships no pkg-config file on Debian 12; its header and library are plain.
find_path(ESPEAK_NG_INCLUDE_DIR espeak-ng/speak_lib.h REQUIRED)
find_library(ESPEAK_NG_LIBRARY espeak-ng REQUIRED)
add_library(espeak_ng::espeak_ng UNKNOWN IMPORTED)
set_target_properties(espeak_ng::espeak_ng PROPERTIES IMPORTED_LOCATION ${ESPEAK_NG_LIBRARY}
		      INTERFACE_INCLUDE_DIRECTORIES ${ESPEAK_NG_INCLUDE_DIR})

if(TH_BUILD_TESTS)
	find_package(GTest REQUIRED)
endif()
if(TH_BUILD_BENCH)
	find_package(benchmark REQUIRED)
endif()

# liblo: an OSC implementation, the VMC tests' receiver (live/vmc_sender writes
# its bundles itself, allocation-free).
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)
