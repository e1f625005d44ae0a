#include "capture/corpus_summary.h"

#include <set>
#include <vector>

#include "capture/corpus_layout.h"
#include "platform/htk_label.h"

namespace th {

Result<CorpusSummary> summariseCorpus(const Corpus &corpus)
{
	CorpusSummary out;
	std::set<std::string> diphones;
	for (const std::string &id : corpus.info().takes) {
		Result<TakeInfo> take = corpus.readTake(id);
		if (!take)
			return take.error();
		++out.takes;
		out.frames += take->frameCount;
		out.seconds += take->duration;
		out.incompleteTakes += take->complete ? 0 : 1;
		Result<std::vector<Label>> labels =
		        readHtkLabels(corpus.takeDir(id) / corpus_file::kPhones);
		if (!labels)
			continue; // not yet aligned
		++out.labelledTakes;
		for (size_t i = 0; i < labels->size(); ++i) {
			const std::string &p = (*labels)[i].name;
			if (p == "sil")
				continue;
			++out.spokenPhones;
			++out.phones[p];
			if (i + 1 < labels->size() && (*labels)[i + 1].name != "sil")
				diphones.insert(p + "-" + (*labels)[i + 1].name);
		}
	}
	out.diphones = diphones.size();
	return out;
}

} // namespace th
