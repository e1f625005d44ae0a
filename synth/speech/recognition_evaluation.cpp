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

// What every utterance adds to the figures.
class Scorer
{
public:
	Scorer(PhoneRecognizer &recognizer, const RecognitionOptions &options)
	        : r_(recognizer), options_(options)
	{}

	// One utterance: `audio` fed in blocks, its final phones against `truth`.
	Status add(const AudioClip &audio, const std::vector<Label> &truth)
	{
		const auto t0 = std::chrono::steady_clock::now();
		if (Status s = r_.start(audio.sampleRate, audio.channels); !s)
			return s;
		const size_t block = static_cast<size_t>(std::max(
		                             1, audio.sampleRate * options_.blockMs / 1000)) *
		                     static_cast<size_t>(audio.channels);
		// The partial hypothesis after each block, and how much audio it had.
		std::vector<std::pair<int64_t, std::vector<Label>>> partials;
		for (size_t at = 0; at < audio.samples.size(); at += block) {
			const size_t n = std::min(block, audio.samples.size() - at);
			if (Status s = r_.feed(std::span(audio.samples).subspan(at, n)); !s)
				return s;
			const int64_t fedFrames = static_cast<int64_t>(
			        (at + n) / static_cast<size_t>(audio.channels));
			partials.emplace_back(fedFrames * 100 / audio.sampleRate, r_.hypothesis());
		}
		Result<std::vector<Label>> final = r_.finish();
		if (!final)
			return final.error();
		e_.decodeSeconds +=
		        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
		                .count();
		e_.audioSeconds += static_cast<double>(audio.frames()) / audio.sampleRate;

		const BoundaryComparison c = compareBoundaries(truth, *final);
		e_.truthPhones += c.truthPhones;
		e_.recognisedPhones += c.hypothesisPhones;
		e_.edits += c.edits;
		e_.matchedPhones += c.matchedPhones;
		offsets_.insert(offsets_.end(), c.offsets.begin(), c.offsets.end());

		// Stability: frame f, seen by the partial made lag later, against the final.
		for (int lag : options_.lagsMs) {
			const int64_t lagFrames = lag / 10;
			for (const auto &[fed, hyp] : partials) {
				const int64_t f = fed - 1 - lagFrames;
				if (f < 0)
					continue;
				const std::string *want = phoneAt(*final, f);
				const std::string *got = phoneAt(hyp, f);
				++seen_[lag];
				agree_[lag] += want && got && *want == *got;
			}
		}
		++e_.takes;
		return {};
	}

	RecognitionEvaluation &evaluation() { return e_; }

	RecognitionEvaluation finish()
	{
		e_.boundaries = boundaryStats(offsets_);
		for (int lag : options_.lagsMs)
			e_.stability[lag] = seen_[lag] ? static_cast<double>(agree_[lag]) /
			                                         static_cast<double>(seen_[lag])
			                               : 0;
		return std::move(e_);
	}

private:
	PhoneRecognizer &r_;
	const RecognitionOptions &options_;
	RecognitionEvaluation e_;
	std::vector<BoundaryOffset> offsets_;
	std::map<int, int64_t> agree_, seen_;
};

Status checkBlock(const RecognitionOptions &options)
{
	if (options.blockMs < 1 || options.blockMs > 1000)
		return Error(ErrorCode::InvalidArgument,
		             "blocks of 1 to 1000 ms, not " + std::to_string(options.blockMs));
	return {};
}

} // namespace

Result<RecognitionEvaluation> evaluateRecognition(const Corpus &corpus,
                                                  const std::string &truthName,
                                                  const RecognitionOptions &options,
                                                  const TakeProgress &progress)
{
	if (corpus.info().takes.empty())
		return Error(ErrorCode::InvalidArgument, corpus.dir().string() + ": no takes");
	if (Status s = checkBlock(options); !s)
		return s.error();
	Result<std::unique_ptr<PhoneRecognizer>> recognizer =
	        PhoneRecognizer::create(options.recognizer);
	if (!recognizer)
		return recognizer.error();
	Scorer scorer(**recognizer, options);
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
		if (Status s = scorer.add(*audio, *truth); !s)
			return s.error().withContext("take " + id);
		if (progress)
			progress(static_cast<int>(k + 1), static_cast<int>(ids.size()), id);
	}
	return scorer.finish();
}

Result<RecognitionEvaluation>
evaluateRecognitionOfRecordings(std::span<const TakeListEntry> recordings,
                                const ForcedAlignerOptions &aligner,
                                const RecognitionOptions &options, const TakeProgress &progress)
{
	if (recordings.empty())
		return Error(ErrorCode::InvalidArgument, "no recordings to recognise");
	if (Status s = checkBlock(options); !s)
		return s.error();
	Result<std::unique_ptr<ForcedAligner>> align = ForcedAligner::create(aligner);
	if (!align)
		return align.error();
	Result<std::unique_ptr<PhoneRecognizer>> recognizer =
	        PhoneRecognizer::create(options.recognizer);
	if (!recognizer)
		return recognizer.error();
	Scorer scorer(**recognizer, options);
	for (size_t k = 0; k < recordings.size(); ++k) {
		const TakeListEntry &rec = recordings[k];
		const std::string where = rec.recording.string();
		Result<AudioClip> audio = readWav(rec.recording);
		if (!audio)
			return audio.error();
		// A transcript the aligner cannot fit to its audio (a word it cannot
		// spell, a prompt read otherwise) leaves no truth to score against:
		// that recording is set aside and named, not guessed at.
		Result<std::vector<Label>> truth = (*align)->align(*audio, rec.transcript);
		if (!truth) {
			scorer.evaluation().skipped.push_back(where + ": " +
			                                      truth.error().message());
		} else if (Status s = scorer.add(*audio, *truth); !s) {
			return s.error().withContext(where);
		}
		if (progress)
			progress(static_cast<int>(k + 1), static_cast<int>(recordings.size()),
			         rec.recording.filename().string());
	}
	if (scorer.evaluation().takes == 0)
		return Error(ErrorCode::InvalidArgument,
		             "none of the " + std::to_string(recordings.size()) +
		                     " recordings could be aligned to its transcript; the first: " +
		                     scorer.evaluation().skipped.front());
	return scorer.finish();
}

} // namespace th
