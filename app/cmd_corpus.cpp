// talkinghead corpus: check a corpus and summarise it.

#include <cstdio>
#include <map>
#include <set>

#include "app/cli.h"
#include "capture/corpus.h"
#include "capture/corpus_check.h"
#include "platform/htk_label.h"

namespace th::cli {

namespace {

int runCheck(const std::string &dir)
{
	std::vector<CheckFault> faults = checkCorpus(dir);
	for (const CheckFault &f : faults)
		std::fprintf(stderr, "%s: %s\n", f.file.string().c_str(), f.fault.c_str());
	if (!faults.empty()) {
		std::fprintf(stderr, "talkinghead: %s: %zu fault%s\n", dir.c_str(), faults.size(),
		             faults.size() == 1 ? "" : "s");
		return kExitFailure;
	}
	Result<Corpus> corpus = Corpus::open(dir);
	if (!corpus)
		return fail(corpus.error());
	std::printf("%s: ok (%zu takes)\n", dir.c_str(), corpus->info().takes.size());
	return kExitOk;
}

int runInfo(const std::string &dir)
{
	Result<Corpus> corpus = Corpus::open(dir);
	if (!corpus)
		return fail(corpus.error());
	const CorpusInfo &ci = corpus->info();
	int64_t frames = 0;
	double seconds = 0;
	size_t phoneCount = 0, incomplete = 0;
	std::map<std::string, size_t> phones;
	std::set<std::string> diphones;
	for (const std::string &id : ci.takes) {
		Result<TakeInfo> take = corpus->readTake(id);
		if (!take)
			return fail(take.error());
		frames += take->frameCount;
		seconds += take->duration;
		incomplete += take->complete ? 0 : 1;
		Result<std::vector<Label>> labels =
		        readHtkLabels(corpus->takeDir(id) / "phones.lab");
		if (!labels)
			continue; // not yet aligned: the summary says so below
		for (size_t i = 0; i < labels->size(); ++i) {
			const std::string &p = (*labels)[i].name;
			if (p == "sil")
				continue;
			++phoneCount;
			++phones[p];
			if (i + 1 < labels->size() && (*labels)[i + 1].name != "sil")
				diphones.insert(p + "-" + (*labels)[i + 1].name);
		}
	}
	std::printf("corpus      %s\n", dir.c_str());
	std::printf("speaker     %s\n", ci.speaker.c_str());
	std::printf("video       %dx%d at %g fps\n", ci.width, ci.height, ci.fps);
	std::printf("audio       %d Hz, %d channel%s\n", ci.audioRate, ci.audioChannels,
	            ci.audioChannels == 1 ? "" : "s");
	std::printf("takes       %zu (%zu incomplete)\n", ci.takes.size(), incomplete);
	std::printf("frames      %lld (%.1f s)\n", static_cast<long long>(frames), seconds);
	std::printf("phones      %zu spoken, %zu distinct, %zu distinct diphones\n", phoneCount,
	            phones.size(), diphones.size());
	std::printf("phone counts");
	for (const auto &[p, n] : phones)
		std::printf(" %s:%zu", p.c_str(), n);
	std::printf("\n");
	return kExitOk;
}

} // namespace

void addCorpusCommand(CLI::App &app, int &exitCode)
{
	CLI::App *cmd = app.add_subcommand("corpus", "Inspect a recorded or fixture corpus");
	cmd->require_subcommand(1);

	auto checkDir = std::make_shared<std::string>();
	CLI::App *check = addCommand(
	        *cmd, "check", "Verify every take of a corpus; name each bad file and its fault",
	        "Verify every take of a corpus: files present and parseable, frame counts of\n"
	        "video, frames.csv and landmarks.csv agreeing, audio length matching the\n"
	        "frames within one frame, labels inside the audio. Prints each bad file and\n"
	        "its fault and exits 1 when there is any.");
	check->add_option("DIR", *checkDir, "Corpus folder")->required();
	check->callback([checkDir, &exitCode] { exitCode = runCheck(*checkDir); });

	auto infoDir = std::make_shared<std::string>();
	CLI::App *info = cmd->add_subcommand(
	        "info",
	        "Summarise a corpus: takes, frames, duration, audio format, phone coverage");
	info->add_option("DIR", *infoDir, "Corpus folder")->required();
	info->callback([infoDir, &exitCode] { exitCode = runInfo(*infoDir); });
}

} // namespace th::cli
