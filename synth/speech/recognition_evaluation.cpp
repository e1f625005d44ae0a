#include "synth/speech/recognition_evaluation.h"

#include <algorithm>
#include <chrono>

#include "capture/corpus_layout.h"
#include "platform/htk_label.h"
#include "platform/wav.h"

namespace th {

namespace {

constexpr int64_t kFrameHtk = kHtkUnitsPerSecond / 100; // the recogniser's 10 ms frames

// The phone `labels` put at 10 ms frame `f` ("" past their end).
const std::string *phoneAt(const std::vector<Label> &labels, int64_t f)
{
	const int64_t t = f * kFrameHtk + kFrameHtk / 2;
	auto it = std::upper_bound(labels.begin(), labels.end(), t,
	                           [](int64_t v, const Label &l) { return v < l.end; });
	return it != labels.end() && it->start <= t ? &it->name : nullptr;
}

} // namespace

Result<RecognitionEvaluation> evaluateRecognition(const Corpus &corpus,
                                                  const std::string &truthName,
                                                  const RecognitionOptions &options,
                                                  const TakeProgress &progress)
{
	if (corpus.info().takes.empty())
		return Error(ErrorCode::InvalidArgument, corpus.dir().string() + ": no takes");
	if (options.blockMs < 1 || options.blockMs > 1000)
		return Error(ErrorCode::InvalidArgument,
		             "blocks of 1 to 1000 ms, not " + std::to_string(options.blockMs));
	Result<std::unique_ptr<PhoneRecognizer>> recognizer =
	        PhoneRecognizer::create(options.recognizer);
	if (!recognizer)
		return recognizer.error();
	PhoneRecognizer &r = **recognizer;
	RecognitionEvaluation e;
	std::vector<BoundaryOffset> offsets;
	std::map<int, int64_t> agree, seen;
	const std::vector<std::string> &ids = corpus.info().takes;
	for (size_t k = 0; k < ids.size(); ++k) {
		const std::string &id = ids[k];
		const fs::path dir = corpus.takeDir(id);
		Result<std::vector<Label>> truth = readHtkLabels(dir / truthName);
		if (!truth)
			return truth.error().withContext("take " + id);
		Result<AudioClip> audio = readWav(dir / corpus_file::kAudio);
		if (!audio)
			return audio.error().withContext("take " + id);
		const auto t0 = std::chrono::steady_clock::now();
		if (Status s = r.start(audio->sampleRate, audio->channels); !s)
			return s.error().withContext("take " + id);
		const size_t block = static_cast<size_t>(std::max(
		                             1, audio->sampleRate * options.blockMs / 1000)) *
		                     static_cast<size_t>(audio->channels);
		// The partial hypothesis after each block, and how much audio it had.
		std::vector<std::pair<int64_t, std::vector<Label>>> partials;
		for (size_t at = 0; at < audio->samples.size(); at += block) {
			const size_t n = std::min(block, audio->samples.size() - at);
			if (Status s = r.feed(std::span(audio->samples).subspan(at, n)); !s)
				return s.error().withContext("take " + id);
			const int64_t fedFrames = static_cast<int64_t>(
			        (at + n) / static_cast<size_t>(audio->channels));
			partials.emplace_back(fedFrames * 100 / audio->sampleRate, r.hypothesis());
		}
		Result<std::vector<Label>> final = r.finish();
		if (!final)
			return final.error().withContext("take " + id);
		e.decodeSeconds +=
		        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
		                .count();
		e.audioSeconds += static_cast<double>(audio->frames()) / audio->sampleRate;

		const BoundaryComparison c = compareBoundaries(*truth, *final);
		e.truthPhones += c.truthPhones;
		e.recognisedPhones += c.hypothesisPhones;
		e.edits += c.edits;
		e.matchedPhones += c.matchedPhones;
		offsets.insert(offsets.end(), c.offsets.begin(), c.offsets.end());

		// Stability: frame f, seen by the partial made lag later, against the final.
		for (int lag : options.lagsMs) {
			const int64_t lagFrames = lag / 10;
			for (const auto &[fed, hyp] : partials) {
				const int64_t f = fed - 1 - lagFrames;
				if (f < 0)
					continue;
				const std::string *want = phoneAt(*final, f);
				const std::string *got = phoneAt(hyp, f);
				++seen[lag];
				agree[lag] += want && got && *want == *got;
			}
		}
		++e.takes;
		if (progress)
			progress(static_cast<int>(k + 1), static_cast<int>(ids.size()), id);
	}
	e.boundaries = boundaryStats(offsets);
	for (int lag : options.lagsMs)
		e.stability[lag] =
		        seen[lag] ? static_cast<double>(agree[lag]) / static_cast<double>(seen[lag])
		                  : 0;
	return e;
}

} // namespace th
