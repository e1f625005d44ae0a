#include "synth/speech/alignment_evaluation.h"

#include "synth/speech/phone_set.h"

namespace th {

int innerPauses(std::span<const Label> labels)
{
	int n = 0;
	for (size_t i = 1; i + 1 < labels.size(); ++i)
		n += labels[i].name == "sil";
	return n;
}

Result<AlignmentEvaluation> evaluateAlignment(const Corpus &corpus, const std::string &truthName,
                                              const ForcedAlignerOptions &options, int threads,
                                              const TakeProgress &progress)
{
	const std::vector<std::string> &ids = corpus.info().takes;
	if (ids.empty())
		return Error{ ErrorCode::InvalidArgument,
			      corpus.dir().string() + ": the corpus has no takes to align" };
	std::vector<std::vector<Label>> truth;
	for (const std::string &id : ids) {
		Result<std::vector<Label>> t = readHtkLabels(corpus.takeDir(id) / truthName);
		if (!t)
			return t.error().withContext("take " + id + ": ground truth");
		truth.push_back(std::move(*t));
	}
	Result<std::vector<Result<std::vector<Label>>>> run =
	        alignCorpus(options, corpus, threads, progress);
	if (!run)
		return run.error();

	AlignmentEvaluation out;
	out.takes = ids.size();
	std::vector<BoundaryOffset> all;
	std::map<std::string, std::vector<BoundaryOffset>> byClass;
	for (size_t i = 0; i < ids.size(); ++i) {
		const Result<std::vector<Label>> &aligned = (*run)[i];
		if (!aligned) {
			out.failures.push_back(aligned.error().message());
			continue;
		}
		++out.aligned;
		const BoundaryComparison c = compareBoundaries(truth[i], *aligned);
		out.truthInnerPauses += innerPauses(truth[i]);
		out.alignedInnerPauses += innerPauses(*aligned);
		out.samePhones += c.samePhones;
		out.truthPhones += c.truthPhones;
		out.matchedPhones += c.matchedPhones;
		for (const BoundaryOffset &o : c.offsets) {
			Result<Phone> p = phoneFromName(o.phone);
			byClass[p ? std::string(phoneClassName(phoneClass(*p))) : "unknown"]
			        .push_back(o);
		}
		all.insert(all.end(), c.offsets.begin(), c.offsets.end());
		out.perTake.push_back({ ids[i], boundaryStats(c.offsets), c.samePhones });
	}
	out.overall = boundaryStats(all);
	for (const auto &[name, offsets] : byClass)
		out.byClass[name] = boundaryStats(offsets);
	return out;
}

} // namespace th
