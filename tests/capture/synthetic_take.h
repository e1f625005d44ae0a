#pragma once

// Small synthetic corpora for the capture tests, written with TakeWriter: a
// 64x48 frame with a bright square whose position encodes the frame index,
// 8 kHz mono audio with a click at the time of every fifth frame, phone labels
// and landmarks covering the take.

#include <cmath>
#include <cstdlib>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "capture/corpus.h"
#include "temp_dir.h"

namespace th::test {

struct SyntheticSpec {
	int frames = 10;
	double fps = 50;
	int audioRate = 8000;
	int64_t firstFrameNs = 5'000'000'000; // 5 s on the capture clock
	int64_t audioLeadNs = 12'000'000;     // audio starts 12 ms before the first frame
	bool phones = true;
	bool landmarks = true;
};

inline CorpusInfo syntheticCorpusInfo(const SyntheticSpec &spec)
{
	CorpusInfo ci;
	ci.width = 64;
	ci.height = 48;
	ci.fps = spec.fps;
	ci.audioRate = spec.audioRate;
	ci.audioChannels = 1;
	ci.speaker = "synthetic";
	return ci;
}

inline cv::Mat syntheticImage(int index)
{
	cv::Mat img(48, 64, CV_8UC3, cv::Scalar(30, 40, 50));
	const int x = 2 + (index * 5) % 52;
	cv::rectangle(img, cv::Rect(x, 16, 10, 16), cv::Scalar(250, 250, 250), cv::FILLED);
	return img;
}

// Where the bright square of a decoded frame is (its left edge), to identify frames.
inline int squarePosition(const cv::Mat &bgr)
{
	cv::Mat gray;
	cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
	for (int x = 0; x < gray.cols; x++)
		if (gray.at<uint8_t>(24, x) > 160)
			return x;
	return -1;
}

inline int64_t frameTimeNs(const SyntheticSpec &spec, int i)
{
	return spec.firstFrameNs + static_cast<int64_t>(std::llround(i * 1e9 / spec.fps));
}

// The audio: silence with a click (one full-scale sample) at the time of every
// fifth frame, so replay tests can find frame times in the audio.
inline std::vector<int16_t> syntheticAudio(const SyntheticSpec &spec)
{
	const int64_t audioStart = spec.firstFrameNs - spec.audioLeadNs;
	const double seconds = spec.frames / spec.fps;
	std::vector<int16_t> audio(static_cast<size_t>(std::llround(seconds * spec.audioRate)), 0);
	for (int i = 0; i < spec.frames; i += 5) {
		const int64_t at =
		        (frameTimeNs(spec, i) - audioStart) * spec.audioRate / 1'000'000'000;
		if (at >= 0 && at < static_cast<int64_t>(audio.size()))
			audio[static_cast<size_t>(at)] = 30000;
	}
	return audio;
}

// Writes take `id` into `corpus` and commits it.
inline void writeSyntheticTake(Corpus &corpus, const std::string &id, const SyntheticSpec &spec)
{
	TakeInfo info;
	info.id = id;
	info.transcript = "the synthetic sentence " + id;
	info.source = "test";
	info.audioStartNs = spec.firstFrameNs - spec.audioLeadNs;
	auto w = TakeWriter::begin(corpus, info);
	ASSERT_TRUE(w) << w.error().message();
	for (int i = 0; i < spec.frames; i++)
		ASSERT_TRUE((*w)->writeFrame(syntheticImage(i), frameTimeNs(spec, i)));
	if (spec.audioRate > 0) {
		const std::vector<int16_t> audio = syntheticAudio(spec);
		// In uneven chunks, as a capture thread would hand them over.
		size_t done = 0;
		for (size_t chunk = 100; done < audio.size(); chunk += 37) {
			const size_t n = std::min(chunk, audio.size() - done);
			ASSERT_TRUE((*w)->writeAudio(std::span(audio).subspan(done, n)));
			done += n;
		}
	}
	const int64_t end = static_cast<int64_t>(std::llround(spec.frames / spec.fps * 1e7));
	if (spec.phones)
		(*w)->setPhones({ { 0, end / 4, "sil" },
		                  { end / 4, end / 2, "hh" },
		                  { end / 2, end * 3 / 4, "ay" },
		                  { end * 3 / 4, end, "sil" } });
	if (spec.landmarks) {
		LandmarkTable t;
		t.numPoints = 2;
		for (int i = 0; i < spec.frames; i++) {
			t.frame.push_back(i);
			for (double v : { 1.0 * i, 2.0, 3.5, 4.25 * i })
				t.xy.push_back(v);
		}
		(*w)->setLandmarks(std::move(t));
	}
	Status s = (*w)->commit();
	ASSERT_TRUE(s) << s.error().message();
}

// A corpus in a fresh folder `dir/corpus` with one committed take "t1".
inline Corpus makeSyntheticCorpus(const TempDir &dir, const SyntheticSpec &spec = {},
                                  const std::string &id = "t1")
{
	Result<Corpus> c = Corpus::create(dir / "corpus", syntheticCorpusInfo(spec));
	if (!c) {
		ADD_FAILURE() << c.error().message();
		std::abort();
	}
	writeSyntheticTake(*c, id, spec);
	return *c;
}

} // namespace th::test
