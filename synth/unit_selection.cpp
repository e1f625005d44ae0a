#include "synth/unit_selection.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(UnitSelection)

namespace {

using enum Phone;

// Visually close phones, nearest first: the same place of articulation (the lips
// hide the difference between voiced and voiceless, oral and nasal), then the
// next place; vowels by lip rounding and opening. Only used for phones the
// codebook has never seen, where the data has nothing to say.
struct Neighbours {
	Phone phone;
	std::array<Phone, 4> near;
	int count;
};
constexpr std::array<Neighbours, kPhoneCount> kNeighbours = { {
	{ Aa, { Ah, Ao, Ae }, 3 }, { Ae, { Eh, Aa, Ah }, 3 },
	{ Ah, { Aa, Ae, Eh }, 3 }, { Ao, { Aa, Ow, Ah }, 3 },
	{ Aw, { Aa, Ow, Ao }, 3 }, { Ay, { Aa, Ae, Ah }, 3 },
	{ B, { P, M }, 2 },        { Ch, { Jh, Sh, Zh }, 3 },
	{ D, { T, N, Z, L }, 4 },  { Dh, { Th, F, V }, 3 },
	{ Eh, { Ey, Ae, Ih }, 3 }, { Er, { R, Ah }, 2 },
	{ Ey, { Eh, Ih, Iy }, 3 }, { F, { V }, 1 },
	{ G, { K, Ng }, 2 },       { Hh, { K, G, Ah }, 3 },
	{ Ih, { Iy, Eh, Ey }, 3 }, { Iy, { Ih, Y, Ey }, 3 },
	{ Jh, { Ch, Zh, Sh }, 3 }, { K, { G, Ng, Hh }, 3 },
	{ L, { N, D, T }, 3 },     { M, { B, P }, 2 },
	{ N, { D, T, L }, 3 },     { Ng, { N, K, G }, 3 },
	{ Ow, { Ao, Uw, Uh }, 3 }, { Oy, { Ao, Ow }, 2 },
	{ P, { B, M }, 2 },        { R, { Er, W }, 2 },
	{ S, { Z, T, D }, 3 },     { Sh, { Zh, Ch, Jh }, 3 },
	{ T, { D, N, S, Z }, 4 },  { Th, { Dh, F, V }, 3 },
	{ Uh, { Uw, Ow }, 2 },     { Uw, { Uh, Ow, W }, 3 },
	{ V, { F }, 1 },           { W, { Uw, Uh, Ow }, 3 },
	{ Y, { Iy, Ih }, 2 },      { Z, { S, D, T }, 3 },
	{ Zh, { Sh, Jh, Ch }, 3 }, { Sil, {}, 0 },
} };

// Eq. (3) accepts any width; the context arrays live on the stack up to this one.
constexpr int kMaxContext = 16;

constexpr double kScoreTolerance = 1e-12;

std::string seconds(double s)
{
	std::ostringstream o;
	o.precision(3);
	o << std::fixed << s;
	return o.str();
}

} // namespace

double contextScore(const SimilarityMatrix &similarity, std::span<const Phone> targetLeft,
                    std::span<const Phone> targetRight, std::span<const Phone> unitLeft,
                    std::span<const Phone> unitRight)
{
	double s = 0;
	for (size_t i = 0; i < targetLeft.size(); ++i)
		s += similarity.S(unitLeft[i], targetLeft[i]) / static_cast<double>(i + 2);
	for (size_t i = 0; i < targetRight.size(); ++i)
		s += similarity.S(unitRight[i], targetRight[i]) / static_cast<double>(i + 2);
	return s;
}

std::span<const Phone> visualNeighbours(Phone phone)
{
	const Neighbours &n = kNeighbours[static_cast<size_t>(phoneIndex(phone))];
	return { n.near.data(), static_cast<size_t>(n.count) };
}

Result<std::vector<TargetPhone>> targetPhones(std::span<const Label> labels)
{
	if (labels.empty())
		return Error{ ErrorCode::InvalidArgument, "nothing to synthesise: no phones" };
	std::vector<TargetPhone> out;
	out.reserve(labels.size() + 2);
	double previousEnd = 0;
	for (size_t i = 0; i < labels.size(); ++i) {
		const Label &l = labels[i];
		// Built only for an error: no allocation per phone on the way.
		auto where = [&] {
			return "phone " + std::to_string(i + 1) + " ('" + l.name + "', " +
			       seconds(l.startSeconds()) + "-" + seconds(l.endSeconds()) + " s)";
		};
		Result<Phone> phone = phoneFromName(l.name);
		if (!phone)
			return Error{ ErrorCode::InvalidArgument,
				      where() + ": not a phone of the phone set (ARPAbet in lower "
				                "case, or sil)" };
		if (l.start < 0 || l.end <= l.start)
			return Error{
				ErrorCode::InvalidArgument,
				where() + ": must start at or after 0 and end after it starts"
			};
		if (l.startSeconds() < previousEnd - 1e-9)
			return Error{ ErrorCode::InvalidArgument,
				      where() + ": starts before the phone before it ends" };
		double start = l.startSeconds();
		if (start > previousEnd + 1e-9) {
			// A gap is silence, merged into a silence on either side of it.
			if (!out.empty() && out.back().phone == Sil)
				out.back().end = start;
			else if (*phone == Sil)
				start = previousEnd;
			else
				out.push_back({ Sil, previousEnd, start, true });
		}
		out.push_back({ *phone, start, l.endSeconds(), false });
		previousEnd = l.endSeconds();
	}
	return out;
}

UnitSelector::UnitSelector(const Codebook &codebook, int context)
        : codebook_(codebook), context_(context)
{
	auto examples = [&](Phone p) { return codebook.segmentsOf(p).size(); };
	Phone most = Sil;
	for (Phone p : allPhones())
		if (examples(p) > examples(most))
			most = p;
	for (Phone p : allPhones()) {
		Phone use = p;
		if (examples(p) == 0) {
			use = most;
			bool found = false;
			for (Phone q : visualNeighbours(p))
				if (examples(q) > 0) {
					use = q;
					found = true;
					break;
				}
			if (!found) {
				size_t best = 0;
				for (Phone q : allPhones())
					if (phoneClass(q) == phoneClass(p) && examples(q) > best) {
						best = examples(q);
						use = q;
					}
			}
			TH_LOG(UnitSelection, Debug)
			        << "no example of /" << phoneName(p) << "/ in the codebook: /"
			        << phoneName(use) << "/ stands in for it";
		}
		standIn_[static_cast<size_t>(phoneIndex(p))] = use;
	}
}

Result<UnitSelector> UnitSelector::create(const Codebook &codebook, int context)
{
	if (codebook.segments().empty())
		return Error{ ErrorCode::InvalidArgument,
			      "unit selection: the codebook has no phone segments" };
	if (context < 0 || context > kMaxContext)
		return Error{ ErrorCode::InvalidArgument,
			      "unit selection: the context width must be 0 to " +
			              std::to_string(kMaxContext) + ", got " +
			              std::to_string(context) };
	return UnitSelector(codebook, context);
}

void UnitSelector::select(std::span<const TargetPhone> phones, size_t k, int n,
                          std::vector<UnitChoice> &out) const
{
	out.clear();
	const Phone phone = standIn(phones[k].phone);
	const size_t width = static_cast<size_t>(context_);
	std::array<Phone, kMaxContext> tl{}, tr{}, ul{}, ur{};
	for (size_t i = 0; i < width; ++i) {
		tl[i] = k >= i + 1 ? standIn(phones[k - i - 1].phone) : Sil;
		tr[i] = k + i + 1 < phones.size() ? standIn(phones[k + i + 1].phone) : Sil;
	}
	const std::span<const Phone> targetLeft(tl.data(), width), targetRight(tr.data(), width);
	const std::span<const Phone> unitLeft(ul.data(), width), unitRight(ur.data(), width);

	const std::vector<PhoneSegment> &segments = codebook_.segments();
	const double target = std::max(phones[k].duration(), 1e-6);
	auto warp = [&](int32_t seg) {
		return std::abs(std::log(
		        std::max(segments[static_cast<size_t>(seg)].duration(), 1e-6) / target));
	};
	// a ranks before b.
	auto better = [&](const UnitChoice &a, const UnitChoice &b) {
		if (a.score > b.score + kScoreTolerance)
			return true;
		if (b.score > a.score + kScoreTolerance)
			return false;
		const double wa = warp(a.segment), wb = warp(b.segment);
		if (wa != wb)
			return wa < wb;
		return a.segment < b.segment;
	};

	const size_t keep = static_cast<size_t>(std::max(1, n));
	for (int32_t seg : codebook_.segmentsOf(phone)) {
		for (size_t i = 0; i < width; ++i) {
			const int offset = static_cast<int>(i) + 1;
			ul[i] = codebook_.contextPhone(static_cast<size_t>(seg), -offset);
			ur[i] = codebook_.contextPhone(static_cast<size_t>(seg), offset);
		}
		const UnitChoice c{ seg,
			            contextScore(codebook_.similarity(), targetLeft, targetRight,
			                         unitLeft, unitRight),
			            0.0 };
		// Keep the best `keep`, sorted, by insertion: n is small.
		if (out.size() == keep && !better(c, out.back()))
			continue;
		if (out.size() < keep)
			out.push_back(c);
		else
			out.back() = c;
		for (size_t i = out.size() - 1; i > 0 && better(out[i], out[i - 1]); --i)
			std::swap(out[i], out[i - 1]);
	}

	double total = 0;
	for (const UnitChoice &c : out)
		total += c.score;
	for (UnitChoice &c : out)
		c.weight = total > kScoreTolerance ? c.score / total
		                                   : 1.0 / static_cast<double>(out.size());
}

} // namespace th
