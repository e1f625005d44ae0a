#include "synth/speech/alignment_error.h"

#include <algorithm>
#include <cmath>
#include <string_view>

namespace th {

namespace {

struct SpeechPhone {
	const Label *label;
	bool beforeSilence; // followed by silence or by nothing
};

std::vector<SpeechPhone> speechPhones(std::span<const Label> labels)
{
	std::vector<SpeechPhone> out;
	for (size_t i = 0; i < labels.size(); ++i)
		if (labels[i].name != "sil")
			out.push_back({ &labels[i],
			                i + 1 == labels.size() || labels[i + 1].name == "sil" });
	return out;
}

} // namespace

BoundaryComparison compareBoundaries(std::span<const Label> truth,
                                     std::span<const Label> hypothesis)
{
	const std::vector<SpeechPhone> t = speechPhones(truth);
	const std::vector<SpeechPhone> h = speechPhones(hypothesis);
	BoundaryComparison out;
	out.truthPhones = static_cast<int>(t.size());
	out.hypothesisPhones = static_cast<int>(h.size());

	// Edit distance, d[i][j] between t[0..i) and h[0..j).
	const size_t n = t.size(), m = h.size();
	std::vector<int> d((n + 1) * (m + 1));
	auto at = [&](size_t i, size_t j) -> int & { return d[i * (m + 1) + j]; };
	for (size_t i = 0; i <= n; ++i)
		at(i, 0) = static_cast<int>(i);
	for (size_t j = 0; j <= m; ++j)
		at(0, j) = static_cast<int>(j);
	for (size_t i = 1; i <= n; ++i)
		for (size_t j = 1; j <= m; ++j)
			at(i, j) = std::min({ at(i - 1, j) + 1, at(i, j - 1) + 1,
			                      at(i - 1, j - 1) + (t[i - 1].label->name !=
			                                          h[j - 1].label->name) });
	out.edits = at(n, m);
	out.samePhones = n == m && out.edits == 0;

	// Back from the end, preferring the diagonal so that pairs are kept.
	std::vector<std::pair<size_t, size_t>> pairs;
	for (size_t i = n, j = m; i > 0 || j > 0;) {
		if (i > 0 && j > 0 &&
		    at(i, j) == at(i - 1, j - 1) + (t[i - 1].label->name != h[j - 1].label->name)) {
			if (t[i - 1].label->name == h[j - 1].label->name)
				pairs.emplace_back(i - 1, j - 1);
			--i;
			--j;
		} else if (i > 0 && at(i, j) == at(i - 1, j) + 1) {
			--i;
		} else {
			--j;
		}
	}
	std::reverse(pairs.begin(), pairs.end());
	out.matchedPhones = static_cast<int>(pairs.size());
	for (auto [i, j] : pairs) {
		const Label &a = *t[i].label, &b = *h[j].label;
		out.offsets.push_back({ b.startSeconds() - a.startSeconds(), a.name, false });
		if (t[i].beforeSilence)
			out.offsets.push_back({ b.endSeconds() - a.endSeconds(), a.name, true });
	}
	return out;
}

BoundaryStats boundaryStats(std::span<const BoundaryOffset> offsets)
{
	BoundaryStats s;
	s.count = offsets.size();
	if (offsets.empty())
		return s;
	std::vector<double> v;
	double signedSum = 0;
	for (const BoundaryOffset &o : offsets) {
		v.push_back(std::abs(o.seconds));
		signedSum += o.seconds;
	}
	std::sort(v.begin(), v.end());
	double sum = 0;
	size_t in20 = 0, in50 = 0;
	for (double e : v) {
		sum += e;
		in20 += e <= 0.020;
		in50 += e <= 0.050;
	}
	const auto count = static_cast<double>(v.size());
	s.meanMs = 1000 * sum / count;
	s.biasMs = 1000 * signedSum / count;
	const size_t mid = v.size() / 2;
	s.medianMs = 1000 * (v.size() % 2 ? v[mid] : (v[mid - 1] + v[mid]) / 2);
	s.within20 = static_cast<double>(in20) / count;
	s.within50 = static_cast<double>(in50) / count;
	s.maxMs = 1000 * v.back();
	return s;
}

} // namespace th
