#!/usr/bin/env bash
# Installs every Debian 12 package talkinghead needs to build, test and run.
# Idempotent: does nothing when all are present. Needs root (or sudo).
set -euo pipefail

packages=(
	# toolchain
	build-essential cmake ninja-build pkg-config clang-format
	# libraries (see cmake/dependencies.cmake)
	libopencv-dev libeigen3-dev nlohmann-json3-dev libcli11-dev
	libsndfile1-dev zlib1g-dev
	# FFmpeg's libraries: MJPEG takes, replay, 16 kHz resampling, MP4 (H.264 + AAC)
	libavcodec-dev libavformat-dev libavutil-dev libswscale-dev libswresample-dev
	# libjpeg-turbo's TurboJPEG API: decoding a V4L2 camera's MJPEG for tracking
	libturbojpeg0-dev
	# alsa-lib: microphone capture (alsa: URIs)
	libasound2-dev
	# libcamera: cameras through the libcamera stack (libcamera: URIs)
	libcamera-dev
	# face detection and the generic 68-point predictor (label proposals, baselines)
	libdlib-dev libdlib-data
	# OpenCV contrib's FacemarkAAM: the tracker's baseline in bench/
	libopencv-contrib-dev
	# speech: espeak-ng for text to phones and audio; pocketsphinx with its en-us
	# model (and CMU dictionary) for forced alignment and the fixture sentences
	libespeak-ng-dev espeak-ng-data libpocketsphinx-dev libsphinxbase-dev pocketsphinx-en-us
	# the speech drive's recogniser adapted to the speaker (adapt-recogniser):
	# sphinxtrain's bw and map_adapt, sphinx_fe, pocketsphinx_mdef_convert
	sphinxtrain sphinxbase-utils pocketsphinx
	# real speech for scripts/eval-real-speech.sh: Asterisk's English prompts (a
	# recorded voice, 8 kHz) and their transcripts
	asterisk-core-sounds-en-wav asterisk-core-sounds-en
	# the avatar (Section 5.1): glTF meshes, vector maths, offscreen OpenGL ES 3
	# through EGL on Mesa (surfaceless platform, llvmpipe where there is no GPU)
	libtinygltf-dev libglm-dev libegl-dev libgles-dev libegl-mesa0 libgl1-mesa-dri
	# OSC (liblo): the receiver that checks the VMC sender's bundles in tests
	liblo-dev
	# Xlib for live --preview's window; Xvfb, the X server its test draws it on
	libx11-dev xvfb
	# tests and benchmarks
	libgtest-dev libgmock-dev libbenchmark-dev
	# the libFuzzer build of the fuzz targets (bench/fuzz.sh): clang and its runtimes
	clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
	status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
	[[ "$status" == "install ok installed" ]] || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
	echo "install-deps: all ${#packages[@]} packages present"
	exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo=""
if [[ $(id -u) -ne 0 ]]; then
	command -v sudo >/dev/null || { echo "install-deps: run as root or install sudo" >&2; exit 1; }
	sudo=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
