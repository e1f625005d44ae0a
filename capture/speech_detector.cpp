#include "capture/speech_detector.h"

#include <algorithm>
#include <cmath>

namespace th {

SpeechDetector::SpeechDetector(const SpeechDetectorOptions &options) : options_(options)
{}

void SpeechDetector::feed(std::span<const int16_t> samples, int channels, int rate, int64_t startNs)
{
	if (samples.empty() || channels < 1 || rate < 1)
		return;
	double sum = 0;
	for (int16_t s : samples)
		sum += static_cast<double>(s) * s;
	const double rms = std::sqrt(sum / static_cast<double>(samples.size())) / 32768.0;
	const double db = std::max(-100.0, 20.0 * std::log10(std::max(rms, 1e-6)));
	const double seconds =
	        static_cast<double>(samples.size()) / channels / static_cast<double>(rate);
	const int64_t endNs = startNs + static_cast<int64_t>(seconds * 1e9);

	// The floor: the minimum over the window (a monotonic queue).
	while (!window_.empty() && window_.back().second >= db)
		window_.pop_back();
	window_.emplace_back(endNs, db);
	while (window_.front().first <= endNs - int64_t{ options_.floorWindowMs } * 1'000'000)
		window_.pop_front();
	floorDb_ = window_.front().second;

	const bool loud = db > floorDb_ + options_.onDb;
	const bool quiet = db < floorDb_ + options_.offDb;
	if (!speaking_) {
		if (!loud) {
			loudSinceNs_ = -1;
			return;
		}
		if (loudSinceNs_ < 0)
			loudSinceNs_ = startNs;
		if (endNs - loudSinceNs_ >= int64_t{ options_.minSpeechMs } * 1'000'000) {
			speaking_ = true;
			speechStartNs_ = loudSinceNs_;
			silenceStartNs_ = 0;
			quietSinceNs_ = -1;
		}
		return;
	}
	if (!quiet) {
		quietSinceNs_ = -1;
		return;
	}
	if (quietSinceNs_ < 0)
		quietSinceNs_ = startNs;
	if (endNs - quietSinceNs_ >= int64_t{ options_.trailingSilenceMs } * 1'000'000) {
		speaking_ = false;
		silenceStartNs_ = quietSinceNs_;
		loudSinceNs_ = -1;
	}
}

} // namespace th
