#include "synth/live_speech_evaluation.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "capture/corpus_layout.h"
#include "platform/htk_label.h"
#include "platform/scoped_directory.h"
#include "platform/wav.h"
#include "synth/evaluation.h"
#include "synth/synthesis_baselines.h"
#include "synth/trajectory_metrics.h"

namespace th {

namespace {

// As eval synth: the averages are over the first three shape (appearance)
// parameters.
constexpr int kLeadingParams = 3;

struct Tally {
	double shapeRmse = 0, shapeR = 0, appRmse = 0, appR = 0;
	int takes = 0;
	uint64_t reselections = 0;

	void add(const Eigen::MatrixXd &truth, const Eigen::MatrixXd &got,
	         const Eigen::VectorXd &sd, int ts, int ks, int ka)
	{
		const ParameterScores s =
		        compareParameters(truth.leftCols(ks), got.leftCols(ks), sd.head(ks));
		shapeRmse += finiteMean(s.rmse);
		shapeR += finiteMean(s.r);
		if (ka > 0) {
			const ParameterScores a =
			        compareParameters(truth.middleCols(ts, ka), got.middleCols(ts, ka),
			                          sd.segment(ts, ka));
			appRmse += finiteMean(a.rmse);
			appR += finiteMean(a.r);
		}
		++takes;
	}
	LiveSpeechFigures figures(std::string name, int lagMs, double seconds) const
	{
		LiveSpeechFigures f;
		f.name = std::move(name);
		f.lagMs = lagMs;
		const double n = takes ? takes : 1;
		f.shapeRmse = shapeRmse / n;
		f.shapeR = shapeR / n;
		f.appearanceRmse = appRmse / n;
		f.appearanceR = appR / n;
		f.reselectionsPerSecond =
		        seconds > 0 ? static_cast<double>(reselections) / seconds : 0;
		return f;
	}
};

// `rows` to exactly `frames` rows: cut, or the last row held (the offline
// synthesis holds the last phone's end the same way).
Eigen::MatrixXd toFrames(const Eigen::MatrixXd &rows, Eigen::Index frames, Eigen::Index dims)
{
	Eigen::MatrixXd out(frames, dims);
	for (Eigen::Index f = 0; f < frames; ++f)
		out.row(f) = rows.rows() == 0 ? Eigen::RowVectorXd::Zero(dims)
		                              : rows.row(std::min(f, rows.rows() - 1)).eval();
	return out;
}

} // namespace

Result<LiveSpeechEvaluation> evaluateLiveSpeech(const Corpus &corpus, const FaceModel &model,
                                                const LiveSpeechEvaluationOptions &options,
                                                const TakeProgress &progress)
{
	if (options.lagsMs.empty())
		return Error{ ErrorCode::InvalidArgument, "live speech: no lag to measure at" };
	for (int lag : options.lagsMs)
		if (lag < 0 || lag > 10000)
			return Error{ ErrorCode::InvalidArgument,
				      "live speech: lags of 0 to 10000 ms, not " +
				              std::to_string(lag) };
	if (options.blockMs < 1 || options.blockMs > 1000)
		return Error(ErrorCode::InvalidArgument,
		             "blocks of 1 to 1000 ms, not " + std::to_string(options.blockMs));

	Result<HeldOutSplit> split = splitHeldOut(corpus, options.holdout, options.holdoutShift);
	if (!split)
		return split.error();
	LiveSpeechEvaluation out;
	out.heldOut = std::move(split->heldOut);
	const std::vector<std::string> &training = split->training;

	Result<Codebook> codebook = Codebook::build(corpus, model, training, options.codebook);
	if (!codebook)
		return codebook.error();
	out.codebookTakes = codebook->takes().size();
	Result<Synthesiser> synth = Synthesiser::create(*codebook, options.synthesis);
	if (!synth)
		return synth.error();
	out.fps = synth->fps();
	Result<PhoneMeanBaseline> phoneMean =
	        PhoneMeanBaseline::create(*codebook, options.synthesis.fps);
	if (!phoneMean)
		return phoneMean.error();
	std::vector<IncrementalSynthesiser> incremental;
	for (int lag : options.lagsMs) {
		IncrementalSynthesisOptions o;
		o.synthesis = options.synthesis;
		o.lagSeconds = lag / 1000.0;
		o.historySeconds = options.historySeconds;
		Result<IncrementalSynthesiser> s = IncrementalSynthesiser::create(*codebook, o);
		if (!s)
			return s.error();
		incremental.push_back(std::move(*s));
	}
	// The adapted model lives in a scratch folder of its own, gone at the end.
	ScopedDirectory scratch;
	PhoneRecognizerOptions recognizerOptions = options.recognizer;
	if (options.adaptRecogniser) {
		std::error_code ec;
		const fs::path tmp = fs::temp_directory_path(ec);
		if (ec)
			return Error(ErrorCode::Io,
			             "no folder for temporary files: " + ec.message());
		std::string pattern = (tmp / "th-adapt-XXXXXX").string();
		if (!::mkdtemp(pattern.data()))
			return Error(ErrorCode::Io, pattern + ": cannot make a scratch folder: " +
			                                    std::strerror(errno));
		scratch.reset(pattern);
		SpeakerAdaptationOptions adaptation = options.adaptation;
		adaptation.labelsName = options.codebook.labelsName;
		Result<SpeakerAdaptation> adapted =
		        adaptAcousticModel(corpus, training, scratch.path() / "model", adaptation);
		if (!adapted) {
			// A tool's log is in the scratch folder: it stays for the error to name.
			scratch.release();
			return adapted.error();
		}
		out.adaptationTakes = adapted->takesAligned;
		out.adaptationSeconds = adapted->seconds;
		recognizerOptions.modelDir = scratch.path() / "model";
	}
	Result<std::unique_ptr<PhoneRecognizer>> recognizer =
	        PhoneRecognizer::create(recognizerOptions);
	if (!recognizer)
		return recognizer.error();
	PhoneRecognizer &r = **recognizer;

	Eigen::VectorXd sd = codebook->stdDev();
	for (Eigen::Index i = 0; i < sd.size(); ++i)
		if (!(sd[i] > 0))
			sd[i] = 1;
	const int ts = codebook->shapeParams();
	const int ks = std::min(kLeadingParams, ts);
	const int ka = std::min(kLeadingParams, codebook->appearanceParams());
	out.shapeParamsAveraged = ks;
	const Eigen::Index dims = codebook->dims();

	Tally offlineT, recognisedT, meanT;
	std::vector<Tally> incT(incremental.size());
	std::vector<BoundaryOffset> offsets;
	std::vector<std::vector<Eigen::RowVectorXd>> emitted(incremental.size());
	using Clock = std::chrono::steady_clock;
	auto since = [](Clock::time_point t0) {
		return std::chrono::duration<double>(Clock::now() - t0).count();
	};
	for (size_t k = 0; k < out.heldOut.size(); ++k) {
		const std::string &id = out.heldOut[k];
		const fs::path dir = corpus.takeDir(id);
		Result<std::vector<Label>> labels =
		        readHtkLabels(dir / options.codebook.labelsName);
		if (!labels)
			return labels.error();
		Result<std::vector<Label>> truth = readHtkLabels(dir / options.truthName);
		if (!truth)
			return truth.error();
		Result<TakeInfo> info = corpus.readTake(id);
		if (!info)
			return info.error();
		Result<AudioClip> audio = readWav(dir / corpus_file::kAudio);
		if (!audio)
			return audio.error().withContext("take " + id);

		Synthesis offline;
		if (Status s = synth->synthesise(*labels, offline, info->frameCount); !s)
			return s.error().withContext("take " + id);
		Result<Eigen::MatrixXd> tracked =
		        trackedTrajectoryAt(corpus, id, options.codebook, model, offline.times);
		if (!tracked)
			return tracked.error();
		const Eigen::Index frames = tracked->rows();

		// The audio in blocks, as a microphone delivers it; a synthesiser is
		// told of the hypothesis when a frame of it is due.
		const auto t0 = Clock::now();
		double synthSeconds = 0;
		if (Status s = r.start(audio->sampleRate, audio->channels); !s)
			return s.error().withContext("take " + id);
		for (IncrementalSynthesiser &s : incremental)
			s.reset();
		for (auto &e : emitted)
			e.clear();
		const size_t block = static_cast<size_t>(std::max(
		                             1, audio->sampleRate * options.blockMs / 1000)) *
		                     static_cast<size_t>(audio->channels);
		auto collect = [&](size_t i) {
			const IncrementalSynthesiser &s = incremental[i];
			for (int64_t e = 0; e < s.emittedCount(); ++e) {
				const std::span<const double> p = s.emittedFrame(e);
				emitted[i].push_back(Eigen::Map<const Eigen::RowVectorXd>(
				        p.data(), static_cast<Eigen::Index>(p.size())));
			}
		};
		const size_t ch = static_cast<size_t>(audio->channels);
		for (size_t at = 0; at < audio->samples.size();) {
			// Blocks as the microphone gives them, but none past the
			// sample at which a frame is due (as the speech driver feeds).
			int64_t due = std::numeric_limits<int64_t>::max();
			for (const IncrementalSynthesiser &s : incremental)
				due = std::min(due, s.nextDueSample(audio->sampleRate));
			const int64_t fed = static_cast<int64_t>(at / ch);
			const size_t n = std::min(
			        { block, audio->samples.size() - at,
			          static_cast<size_t>(std::max<int64_t>(1, due - fed)) * ch });
			if (Status s = r.feed(std::span(audio->samples).subspan(at, n)); !s)
				return s.error().withContext("take " + id);
			at += n;
			const int64_t heardFrames = static_cast<int64_t>(at / ch);
			const double heard = static_cast<double>(heardFrames) / audio->sampleRate;
			std::vector<Label> hypothesis;
			bool asked = false;
			for (size_t i = 0; i < incremental.size(); ++i) {
				IncrementalSynthesiser &s = incremental[i];
				if (heardFrames < s.nextDueSample(audio->sampleRate))
					continue;
				if (!asked) {
					hypothesis = r.hypothesis();
					asked = true;
				}
				const auto ts0 = Clock::now();
				if (Status st = s.update(hypothesis, heard); !st)
					return st.error().withContext("take " + id);
				synthSeconds += since(ts0);
				collect(i);
			}
		}
		Result<std::vector<Label>> final = r.finish();
		if (!final)
			return final.error().withContext("take " + id);
		const double seconds = static_cast<double>(audio->frames()) / audio->sampleRate;
		for (size_t i = 0; i < incremental.size(); ++i) {
			const auto ts0 = Clock::now();
			if (Status st = incremental[i].finish(*final, seconds); !st)
				return st.error().withContext("take " + id);
			synthSeconds += since(ts0);
			collect(i);
		}
		out.recogniserSeconds += since(t0) - synthSeconds;
		out.synthesisSeconds += synthSeconds;
		out.audioSeconds += seconds;

		const BoundaryComparison c = compareBoundaries(*truth, *final);
		out.truthPhones += c.truthPhones;
		out.edits += c.edits;
		out.matchedPhones += c.matchedPhones;
		offsets.insert(offsets.end(), c.offsets.begin(), c.offsets.end());

		offlineT.add(*tracked, offline.params, sd, ts, ks, ka);
		Synthesis fromRecognised, mean;
		if (Status s = synth->synthesise(*final, fromRecognised, frames); !s)
			return s.error().withContext("take " + id + ", the recognised phones");
		recognisedT.add(*tracked, fromRecognised.params, sd, ts, ks, ka);
		if (Status s = phoneMean->synthesise(*final, mean, frames); !s)
			return s.error().withContext("take " + id + ", the recognised phones");
		meanT.add(*tracked, mean.params, sd, ts, ks, ka);
		for (size_t i = 0; i < incremental.size(); ++i) {
			Eigen::MatrixXd got(static_cast<Eigen::Index>(emitted[i].size()), dims);
			for (size_t f = 0; f < emitted[i].size(); ++f)
				got.row(static_cast<Eigen::Index>(f)) = emitted[i][f];
			incT[i].add(*tracked, toFrames(got, frames, dims), sd, ts, ks, ka);
		}
		if (progress)
			progress(static_cast<int>(k + 1), static_cast<int>(out.heldOut.size()), id);
	}
	out.boundaries = boundaryStats(offsets);
	out.offline = offlineT.figures("offline synthesis, aligned labels", -1, 0);
	out.offlineRecognised = recognisedT.figures("offline synthesis, recognised phones", -1, 0);
	out.phoneMeanRecognised = meanT.figures("phone mean, recognised phones", -1, 0);
	for (size_t i = 0; i < incremental.size(); ++i) {
		incT[i].reselections = incremental[i].stats().reselections;
		out.incremental.push_back(
		        incT[i].figures("live synthesis", options.lagsMs[i], out.audioSeconds));
	}
	return out;
}

} // namespace th
