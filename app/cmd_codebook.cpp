// talkinghead codebook / similarity: build the synthesis codebook of a tracked,
// labelled corpus (Sections 4, 4.1, 4.2) and show its phoneme similarity matrix
// as in Table 1.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <sstream>

#include "app/cli.h"
#include "synth/codebook.h"
#include "synth/similarity_heat_map.h"
#include "tracking/contact_sheet.h"

namespace th::cli {

namespace {

// Similarity-matrix options given on the command line override the codebook's.
struct SimilarityArgs {
	std::string units, weight, variability;
	double gamma = 0;
	bool any() const { return !units.empty() || !weight.empty() || !variability.empty(); }
};

void addSimilarityOptions(CLI::App &cmd, SimilarityArgs &a)
{
	cmd.add_option("--gamma", a.gamma,
	               "gamma of Eq. (2); 0: automatic (the median distance maps to 0.5)")
	        ->check(CLI::NonNegativeNumber);
	cmd.add_option("--units", a.units,
	               "Parameter units before Eq. (1): raw, model-stddev, corpus-stddev");
	cmd.add_option("--weight", a.weight,
	               "w_k of Eq. (1): none, model-share, joint-share, sqrt-model-share");
	cmd.add_option("--variability", a.variability,
	               "v_i of Eq. (1): none, total-area, mean-area, inverse-mean-area");
}

Result<SimilarityOptions> similarityOptions(const SimilarityArgs &a, SimilarityOptions base)
{
	if (!a.units.empty()) {
		Result<ParameterUnits> u = parseParameterUnits(a.units);
		if (!u)
			return u.error();
		base.units = *u;
	}
	if (!a.weight.empty()) {
		Result<ParameterWeight> w = parseParameterWeight(a.weight);
		if (!w)
			return w.error();
		base.weight = *w;
	}
	if (!a.variability.empty()) {
		Result<VariabilityWeight> v = parseVariabilityWeight(a.variability);
		if (!v)
			return v.error();
		base.variability = *v;
	}
	base.gamma = a.gamma;
	return base;
}

struct CodebookArgs {
	std::string corpus, model, out, addTo;
	CodebookOptions options;
	SimilarityArgs similarity;
	bool gammaGiven = false;
};

int observedPhones(const SimilarityMatrix &s)
{
	int n = 0;
	for (Phone p : allPhones())
		n += s.observed(p);
	return n;
}

int runCodebook(const CodebookArgs &args)
{
	if (int rc = refuseOutputsThatAreInputs({ args.out }, { args.model }))
		return rc;
	const auto t0 = std::chrono::steady_clock::now();
	Result<Corpus> corpus = Corpus::open(args.corpus);
	if (!corpus)
		return fail(corpus.error());
	Result<FaceModel> model = FaceModel::load(args.model);
	if (!model)
		return fail(model.error());
	Result<SimilarityOptions> so = similarityOptions(args.similarity, args.options.similarity);
	if (!so)
		return fail(so.error().message(), kExitUsage);

	CodebookBuildReport report;
	Codebook codebook;
	if (!args.addTo.empty()) {
		Result<Codebook> old = Codebook::load(args.addTo);
		if (!old)
			return fail(old.error());
		codebook = std::move(*old);
		if (Status s = codebook.checkModel(*model, args.addTo); !s)
			return fail(s.error());
		if (Status s = codebook.addTakes(*corpus, *model, args.options, &report); !s)
			return fail(s.error());
		// Options named on the command line replace the codebook's; otherwise it keeps its
		// own.
		if (args.similarity.any() || args.gammaGiven) {
			Result<SimilarityOptions> o =
			        similarityOptions(args.similarity, codebook.similarityOptions());
			if (!o)
				return fail(o.error().message(), kExitUsage);
			if (Status s = codebook.setSimilarityOptions(*o); !s)
				return fail(s.error());
		}
	} else {
		CodebookOptions options = args.options;
		options.similarity = *so;
		Result<Codebook> built = Codebook::build(*corpus, *model, options, &report);
		if (!built)
			return fail(built.error());
		codebook = std::move(*built);
	}
	if (Status s = codebook.save(args.out); !s)
		return fail(s.error());
	const double seconds =
	        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	std::printf("%s: %zu takes (%d added, %d already present, %d without %s, %d without %s), "
	            "%zu phone segments, %d of %d phones observed, gamma %.4g; %.1f s\n",
	            args.out.c_str(), codebook.takes().size(), report.takesAdded,
	            report.takesAlreadyPresent, report.takesWithoutParams,
	            args.options.paramsName.c_str(), report.takesWithoutLabels,
	            args.options.labelsName.c_str(), codebook.segments().size(),
	            observedPhones(codebook.similarity()), kPhoneCount,
	            codebook.similarity().gamma(), seconds);
	if (report.takesLost > 0)
		std::printf("%d takes skipped: the tracker lost the face throughout\n",
		            report.takesLost);
	if (report.framesDropped > 0)
		std::printf("%d frames left out (below --min-confidence or repeated timestamps)\n",
		            report.framesDropped);
	return kExitOk;
}

struct SimilarityCmdArgs {
	std::string codebook, png, phones;
	int top = 3;
	SimilarityArgs similarity;
	bool gammaGiven = false;
};

int runSimilarity(const SimilarityCmdArgs &args)
{
	if (int rc = refuseOutputsThatAreInputs({ args.png }, { args.codebook }))
		return rc;
	Result<Codebook> codebook = Codebook::load(args.codebook);
	if (!codebook)
		return fail(codebook.error());
	if (args.similarity.any() || args.gammaGiven) {
		Result<SimilarityOptions> o =
		        similarityOptions(args.similarity, codebook->similarityOptions());
		if (!o)
			return fail(o.error().message(), kExitUsage);
		if (Status s = codebook->setSimilarityOptions(*o); !s)
			return fail(s.error());
	}
	const SimilarityMatrix &s = codebook->similarity();

	std::vector<Phone> phones;
	if (args.phones.empty()) {
		for (Phone p : allPhones())
			if (s.observed(p))
				phones.push_back(p);
	} else {
		std::stringstream list(args.phones);
		std::string name;
		while (std::getline(list, name, ',')) {
			Result<Phone> p = phoneFromName(name);
			if (!p)
				return fail("--phones: '" + name +
				                    "' is not a phone of the phone set",
				            kExitUsage);
			phones.push_back(*p);
		}
	}
	for (Phone p : phones) {
		std::string line(phoneName(p));
		line += " ";
		if (!s.observed(p))
			line += " (not observed)";
		for (const RankedPhone &r : s.mostSimilar(p, args.top)) {
			char buf[32];
			std::snprintf(buf, sizeof(buf), " %s %.3f",
			              std::string(phoneName(r.phone)).c_str(), r.similarity);
			line += buf;
			line += " ";
		}
		while (!line.empty() && line.back() == ' ')
			line.pop_back();
		std::printf("%s\n", line.c_str());
	}
	if (!args.png.empty()) {
		if (Status st = writePng(args.png, similarityHeatMap(s)); !st)
			return fail(st.error());
	}
	return kExitOk;
}

} // namespace

void addCodebookCommand(CLI::App &app, int &exitCode)
{
	auto args = std::make_shared<CodebookArgs>();
	CLI::App *cmd = addCommand(
	        app, "codebook", "Build the synthesis codebook and phoneme similarity (Section 4)",
	        "Build the synthesis codebook (Sections 4, 4.1, 4.2) from a tracked, labelled\n"
	        "corpus: each take's face-space trajectory as a shape-preserving Hermite curve,\n"
	        "the phone segments indexing it, and the phoneme similarity matrix (Eqs. 1-2).\n"
	        "Takes without a trajectory or labels are skipped with a warning. --add-to\n"
	        "extends an existing codebook with the corpus's takes it does not have yet.");
	cmd->add_option("--corpus", args->corpus, "Corpus folder")->required();
	cmd->add_option("--model", args->model, "Face model the takes were tracked with")
	        ->required();
	cmd->add_option("--out", args->out, "Codebook file to write")->required();
	cmd->add_option("--labels", args->options.labelsName, "Label file name in each take")
	        ->capture_default_str();
	cmd->add_option("--params", args->options.paramsName, "Trajectory file name in each take")
	        ->capture_default_str();
	cmd->add_option("--min-confidence", args->options.minConfidence,
	                "Leave out frames the tracker fitted with less confidence")
	        ->capture_default_str();
	cmd->add_option("--add-to", args->addTo,
	                "Existing codebook to extend (the result goes to --out)");
	addSimilarityOptions(*cmd, args->similarity);
	cmd->callback([args, cmd, &exitCode] {
		args->gammaGiven = cmd->count("--gamma") > 0;
		exitCode = runCodebook(*args);
	});

	auto sargs = std::make_shared<SimilarityCmdArgs>();
	CLI::App *sim = addCommand(
	        app, "similarity", "Print each phone's most similar phones (Table 1)",
	        "Print the phoneme similarity of a codebook as in Table 1: each phone, then its\n"
	        "most similar phones with their scores S (Eq. 2). --png draws the whole matrix.\n"
	        "SimilarityTransform options recompute the matrix from the codebook's "
	        "observations.");
	sim->add_option("--codebook", sargs->codebook, "Codebook file")->required();
	sim->add_option("--png", sargs->png, "Also draw the matrix as a heat map (PNG)");
	sim->add_option("--phones", sargs->phones, "Only these phones, comma-separated (m,f,t,ch)");
	sim->add_option("--top", sargs->top, "Most similar phones per line")
	        ->capture_default_str()
	        ->check(CLI::PositiveNumber);
	addSimilarityOptions(*sim, sargs->similarity);
	sim->callback([sargs, sim, &exitCode] {
		sargs->gammaGiven = sim->count("--gamma") > 0;
		exitCode = runSimilarity(*sargs);
	});
}

} // namespace th::cli
