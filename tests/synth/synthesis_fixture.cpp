#include "synthesis_fixture.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "capture/corpus.h"
#include "platform/frames_csv.h"
#include "synth/speech/phone_set.h"
#include "tracking/face_trajectory.h"

namespace th::test {

std::vector<Label> labels(const std::vector<std::pair<std::string, double>> &phones)
{
	std::vector<Label> out;
	int64_t t = 0;
	for (const auto &[name, seconds] : phones) {
		const int64_t d = std::llround(seconds * kHtkUnitsPerSecond);
		out.push_back({ t, t + d, name });
		t += d;
	}
	return out;
}

std::vector<Label> labels(const std::string &phones, double seconds)
{
	std::vector<std::pair<std::string, double>> list;
	std::istringstream in(phones);
	std::string name;
	while (in >> name)
		list.emplace_back(name, seconds);
	return labels(list);
}

SyntheticTalker SyntheticTalker::forModel(const FaceModel &model)
{
	const int ts = model.shape().numParams();
	const int ta = model.appearance().numParams();
	Eigen::VectorXd sd(ts + ta);
	sd.head(ts) = model.shape().variances().cwiseSqrt();
	sd.tail(ta) = model.appearance().variances().cast<double>().cwiseSqrt();
	SyntheticTalker t;
	t.target.resize(kPhoneCount, ts + ta);
	for (int p = 0; p < kPhoneCount; ++p)
		for (int d = 0; d < ts + ta; ++d)
			t.target(p, d) = p == phoneIndex(Phone::Sil)
			                         ? 0.0
			                         : sd[d] * std::sin(1.7 * p + 0.9 * d + 0.3);
	return t;
}

Eigen::VectorXd SyntheticTalker::value(const std::vector<Label> &phones, double seconds) const
{
	auto index = [&](long k) {
		if (k < 0 || k >= static_cast<long>(phones.size()))
			return phoneIndex(Phone::Sil);
		return phoneIndex(*phoneFromName(phones[static_cast<size_t>(k)].name));
	};
	long k = 0;
	while (k + 1 < static_cast<long>(phones.size()) &&
	       seconds >= phones[static_cast<size_t>(k)].endSeconds())
		++k;
	const Label &l = phones[static_cast<size_t>(k)];
	const double u = std::clamp(
	        (seconds - l.startSeconds()) / (l.endSeconds() - l.startSeconds()), 0.0, 1.0);
	return (target.row(index(k)) +
	        context * ((1 - u) * target.row(index(k - 1)) + u * target.row(index(k + 1))))
	        .transpose();
}

Status writeCorpus(const fs::path &dir, const FaceModel &model, const SyntheticTalker &talker,
                   const std::vector<std::vector<Label>> &takes)
{
	CorpusInfo ci;
	ci.fps = kTestFps;
	ci.speaker = "synthesis test talker";
	Result<Corpus> corpus = Corpus::create(dir, ci);
	if (!corpus)
		return corpus.error();
	const int ts = model.shape().numParams();
	const int ta = model.appearance().numParams();
	for (size_t i = 0; i < takes.size(); ++i) {
		char id[32];
		std::snprintf(id, sizeof(id), "t%03zu", i);
		const fs::path take = corpus->takeDir(id);
		if (Status s = createDirectories(take); !s)
			return s;
		const double duration = takes[i].back().endSeconds();
		const int64_t frames = static_cast<int64_t>(std::ceil(duration * kTestFps - 1e-9));
		TakeInfo info;
		info.id = id;
		info.transcript = "synthetic";
		info.frameCount = frames;
		info.duration = duration;
		info.source = "test";
		info.complete = true;
		std::vector<int64_t> stamps;
		FaceTrajectory traj;
		traj.modelFingerprint = model.fingerprint();
		traj.fps = kTestFps;
		traj.resize(static_cast<size_t>(frames), ts, ta);
		for (int64_t f = 0; f < frames; ++f) {
			stamps.push_back(std::llround(static_cast<double>(f) * 1e9 / kTestFps));
			const Eigen::VectorXd v =
			        talker.value(takes[i], static_cast<double>(f) / kTestFps);
			FaceEncoding e;
			e.pose = model.meanPose();
			e.bs = v.head(ts);
			e.ba = v.tail(ta);
			traj.set(static_cast<size_t>(f), f, 1.0f, e);
		}
		Status s = writeTakeJson(take / "take.json", info);
		if (s)
			s = writeFramesCsv(take / "frames.csv", stamps);
		if (s)
			s = writeHtkLabels(take / "phones.lab", takes[i]);
		if (s)
			s = writeFaceTrajectory(take / "track.params", traj);
		if (s)
			s = corpus->registerTake(id);
		if (!s)
			return s;
	}
	return {};
}

Result<Codebook> buildCodebook(const fs::path &dir, const FaceModel &model,
                               const SyntheticTalker &talker,
                               const std::vector<std::vector<Label>> &takes)
{
	if (Status s = writeCorpus(dir, model, talker, takes); !s)
		return s.error();
	Result<Corpus> corpus = Corpus::open(dir);
	if (!corpus)
		return corpus.error();
	return Codebook::build(*corpus, model);
}

} // namespace th::test
