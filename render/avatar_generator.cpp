#include "render/avatar_generator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "platform/log.h"
#include "tracking/triangulation.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(AvatarGenerator)

namespace {

constexpr double kPi = std::numbers::pi;
// Half-width of the blend between two static colours (hairline, collar), in
// face heights.
constexpr double kSoftEdge = 0.03;

double sgn(double v)
{
	return v < 0 ? -1.0 : 1.0;
}

double smoothstep(double e0, double e1, double x)
{
	const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
	return t * t * (3 - 2 * t);
}

glm::vec4 rgba(const cv::Vec3f &c)
{
	return { c[0], c[1], c[2], 1.0f };
}

// The head: a superellipsoid whose front (z >= 0) is a height field over the
// domain s(x, y) < 1 and whose back is half an ellipsoid on the same rim.
struct Head {
	double ex = 0, ey = 0, yE = 0; // the rim's half-width, half-height and centre
	double depth = 0;              // of the front above the rim's plane (z = 0)
	double backDepth = 0;
	// Flatter than an ellipse across (px) and below the centre (pyDown), so that
	// the cheeks curve back but the chin does not recede much.
	double px = 2.4, pyUp = 2.2, pyDown = 3.5, q = 2.2;

	double s(double x, double y) const
	{
		const double yn = (y - yE) / ey;
		return std::pow(std::abs(x / ex), px) +
		       std::pow(std::abs(yn), yn > 0 ? pyUp : pyDown);
	}
	double baseZ(double x, double y) const
	{
		const double v = s(x, y);
		return v >= 1 ? 0.0 : depth * std::pow(1 - v, 1 / q);
	}
	// The point at angle theta on the level curve s = level (level > 0).
	glm::dvec2 levelPoint(double level, double theta) const
	{
		const double c = std::cos(theta), sn = std::sin(theta);
		const double yn = sgn(sn) * std::pow(level * sn * sn, 1 / (sn > 0 ? pyUp : pyDown));
		return { ex * sgn(c) * std::pow(level * c * c, 1 / px), yE + ey * yn };
	}
};

// The iBUG 68-point features' depth, from the mean shape's landmarks (mesh units).
struct Features {
	bool enabled = false;
	glm::dvec2 bridge, tip, base, alaL, alaR, eyeL, eyeR, mouth, chin;
	std::vector<glm::dvec2> brows;
	double noseWidth = 0, eyeWidth = 0, mouthHalfWidth = 0, mouthHeight = 0;
	double noseHeight = 0;

	static double gauss(glm::dvec2 p, glm::dvec2 c, double r)
	{
		const glm::dvec2 d = (p - c) / r;
		return std::exp(-glm::dot(d, d));
	}

	double z(glm::dvec2 p) const
	{
		if (!enabled)
			return 0.0;
		// Nose: a ridge from the bridge (27) to the tip (30), widening and rising,
		// falling off faster below the tip towards the subnasale (33).
		const glm::dvec2 axis = tip - bridge;
		const double len2 = glm::dot(axis, axis);
		const double tRaw = glm::dot(p - bridge, axis) / len2;
		const double t = std::clamp(tRaw, 0.0, 1.0);
		glm::dvec2 off = p - (bridge + t * axis);
		if (tRaw > 1)
			off *= 1.8; // below the tip
		const double width = noseWidth * (0.22 + 0.33 * t);
		double nose = noseHeight * (0.25 + 0.75 * std::pow(t, 1.5)) *
		              std::exp(-glm::dot(off, off) / (width * width));
		nose = std::max(nose, 0.35 * noseHeight *
		                              std::max(gauss(p, alaL, 0.3 * noseWidth),
		                                       gauss(p, alaR, 0.3 * noseWidth)));
		// Eye sockets (centred a little above the eye) with the eyeballs in them.
		double eyes = 0;
		for (glm::dvec2 e : { eyeL, eyeR }) {
			eyes -= 0.22 * noseHeight *
			        gauss(p, e + glm::dvec2(0, 0.15 * eyeWidth), 0.75 * eyeWidth);
			eyes += 0.10 * noseHeight * gauss(p, e, 0.45 * eyeWidth);
		}
		double brow = 0;
		for (glm::dvec2 b : brows)
			brow = std::max(brow, gauss(p, b, 0.6 * eyeWidth));
		brow *= 0.10 * noseHeight;
		const glm::dvec2 dm = p - mouth;
		const double rx = 1.1 * mouthHalfWidth,
		             ry = 0.9 * mouthHeight + 0.2 * mouthHalfWidth;
		const double lips =
		        0.3 * noseHeight *
		        std::exp(-(dm.x * dm.x) / (rx * rx) - (dm.y * dm.y) / (ry * ry));
		const double chinBump = 0.2 * noseHeight * gauss(p, chin, 0.45 * mouthHalfWidth);
		return nose + eyes + brow + lips + chinBump;
	}
};

struct Builder {
	std::vector<glm::vec3> positions;
	std::vector<glm::vec4> colours;
	std::vector<uint8_t> face;
	std::vector<uint32_t> indices;

	uint32_t add(glm::dvec3 p, glm::vec4 colour, bool isFace)
	{
		positions.emplace_back(p);
		colours.push_back(colour);
		face.push_back(isFace ? 1 : 0);
		return static_cast<uint32_t>(positions.size() - 1);
	}
	// Counter-clockwise seen from +z (the front's height field faces +z).
	void triangleCcwXy(uint32_t a, uint32_t b, uint32_t c)
	{
		const glm::dvec3 pa(positions[a]), pb(positions[b]), pc(positions[c]);
		const double area = (pb.x - pa.x) * (pc.y - pa.y) - (pb.y - pa.y) * (pc.x - pa.x);
		push(a, area >= 0 ? b : c, area >= 0 ? c : b);
	}
	// Facing away from `inside` (for convex pieces: the skull's back, the bust).
	void triangleOutward(uint32_t a, uint32_t b, uint32_t c, glm::dvec3 inside)
	{
		const glm::dvec3 pa(positions[a]), pb(positions[b]), pc(positions[c]);
		const glm::dvec3 n = glm::cross(pb - pa, pc - pa);
		const bool out = glm::dot(n, (pa + pb + pc) / 3.0 - inside) >= 0;
		push(a, out ? b : c, out ? c : b);
	}
	void push(uint32_t a, uint32_t b, uint32_t c)
	{
		indices.push_back(a);
		indices.push_back(b);
		indices.push_back(c);
	}
};

// Signed distance to a polygon, positive inside (OpenCV's pointPolygonTest).
double polygonDistance(const std::vector<cv::Point2f> &polygon, glm::dvec2 p)
{
	return cv::pointPolygonTest(
	        polygon, cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y)), true);
}

// Points of a hexagonal grid of spacing h covering [lo, hi].
std::vector<glm::dvec2> hexGrid(glm::dvec2 lo, glm::dvec2 hi, double h)
{
	std::vector<glm::dvec2> out;
	const double dy = h * std::sqrt(3.0) / 2;
	int row = 0;
	for (double y = lo.y + dy / 2; y < hi.y; y += dy, ++row)
		for (double x = lo.x + (row % 2 ? h / 2 : h / 4); x < hi.x; x += h)
			out.emplace_back(x, y);
	return out;
}

// Catmull-Rom through keys (uniform parameter).
template <size_t K>
double catmullRom(const std::array<double, K> &v, double t)
{
	const int i = std::clamp(static_cast<int>(std::floor(t)), 0, static_cast<int>(K) - 2);
	const double u = t - i;
	const auto at = [&](int k) {
		return v[static_cast<size_t>(std::clamp(k, 0, static_cast<int>(K) - 1))];
	};
	const double p0 = at(i - 1), p1 = at(i), p2 = at(i + 1), p3 = at(i + 2);
	return 0.5 * (2 * p1 + (-p0 + p2) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u * u +
	              (-p0 + 3 * p1 - 3 * p2 + p3) * u * u * u);
}

// What the steps of generateAvatar share: the face placed in mesh units,
// the head sized to it, and the rings that carry the front round to the ears.
struct Layout {
	std::string pointScheme;
	AvatarOptions options;
	Eigen::Index n = 0; // landmarks
	double F = 0;       // face width, mesh units
	std::vector<glm::dvec2> landmarks;
	std::vector<cv::Point2f> hull; // the landmarks' convex hull: the face region
	double h = 0;                  // the face grid's spacing
	glm::dvec2 hullLo{ 0 }, hullHi{ 0 };
	std::vector<glm::dvec2> facePts; // landmarks, hull points, grid
	double yTop = 0, yBot = 0, H = 0, yEye = 0;
	Head head;
	Features feat;
	glm::vec4 skin{ 0 }, hair{ 0 }, shirt{ 0 };
	double yHairFront = 0, yHairSide = 0, yHairBack = 0;
	double hb = 0;                              // the spacing off the face
	int K = 0;                                  // points per ring
	std::vector<std::vector<glm::dvec2>> rings; // from the rim inwards
	std::vector<glm::dvec2> bandPts;            // between the hull and the innermost ring

	// The front's depth: features fade out before the rim, where the back joins.
	double frontZ(glm::dvec2 p) const
	{
		const double fade = smoothstep(0.0, 0.3, 1 - head.s(p.x, p.y));
		return head.baseZ(p.x, p.y) + fade * feat.z(p);
	}
	// The hairline goes round the head: above the forehead at the front, down
	// over the temples to above the ears, down to the nape at the back (t is the
	// angle about the vertical axis, 0 in front, 1 behind).
	glm::vec4 headColour(glm::dvec3 p) const
	{
		const double t = std::abs(std::atan2(p.x, p.z)) / kPi;
		double hairline = yHairFront + (yHairSide - yHairFront) * smoothstep(0.1, 0.3, t);
		hairline += (yHairBack - hairline) * smoothstep(0.55, 0.85, t);
		// A soft edge: a hard threshold would follow the triangles' edges in steps.
		const float w = static_cast<float>(
		        smoothstep(hairline - kSoftEdge * H, hairline + kSoftEdge * H, p.y));
		return glm::mix(skin, hair, w);
	}
};

// The landmarks in mesh units, the face region (their hull) and the face
// vertices: landmarks, points on the hull, a hexagonal grid inside.
Result<Layout> placeFace(const ShapeVector &referenceMean, cv::Size referenceSize,
                         const std::string &pointScheme, const AvatarOptions &options)
{
	Layout L;
	L.pointScheme = pointScheme;
	L.options = options;
	const Eigen::Index n = L.n = referenceMean.size() / 2;
	if (referenceMean.size() % 2 != 0 || n < 3)
		return Error{
			ErrorCode::InvalidArgument,
			"the avatar needs a mean shape of at least 3 points (2N values), not " +
			        std::to_string(referenceMean.size()) + " values"
		};
	if (pointScheme == "ibug68" && n != 68)
		return Error{ ErrorCode::InvalidArgument,
			      "the point scheme is ibug68 but the mean shape has " +
			              std::to_string(n) + " points" };
	if (!referenceMean.allFinite())
		return Error{ ErrorCode::InvalidArgument, "the mean shape is not finite" };
	if (!(options.faceWidth > 0) || options.faceVertices < 100 || options.faceVertices > 200000)
		return Error{ ErrorCode::InvalidArgument,
			      "avatar options: faceWidth must be positive and faceVertices in "
			      "[100, 200000]" };
	double minX = referenceMean[0], maxX = minX, minY = referenceMean[1], maxY = minY;
	for (Eigen::Index i = 0; i < n; ++i) {
		minX = std::min(minX, referenceMean[2 * i]);
		maxX = std::max(maxX, referenceMean[2 * i]);
		minY = std::min(minY, referenceMean[2 * i + 1]);
		maxY = std::max(maxY, referenceMean[2 * i + 1]);
	}
	if (minX < -1 || minY < -1 || maxX > referenceSize.width + 1 ||
	    maxY > referenceSize.height + 1)
		return Error{ ErrorCode::InvalidArgument,
			      "the mean shape does not lie in its " +
			              std::to_string(referenceSize.width) + "x" +
			              std::to_string(referenceSize.height) + " reference frame" };
	if (maxX - minX <= 0 || maxY - minY <= 0)
		return Error{ ErrorCode::InvalidArgument, "the mean shape has no extent" };

	// Reference frame -> mesh: the bounding-box centre at the origin, y up.
	const double F = L.F = options.faceWidth;
	const double scale = F / (maxX - minX);
	const double cx = (minX + maxX) / 2, cy = (minY + maxY) / 2;
	std::vector<glm::dvec2> &landmarks = L.landmarks;
	landmarks.resize(static_cast<size_t>(n));
	for (Eigen::Index i = 0; i < n; ++i)
		landmarks[static_cast<size_t>(i)] = { scale * (referenceMean[2 * i] - cx),
			                              -scale * (referenceMean[2 * i + 1] - cy) };
	for (size_t i = 0; i < landmarks.size(); ++i)
		for (size_t j = 0; j < i; ++j)
			if (glm::distance(landmarks[i], landmarks[j]) < 1e-5 * F)
				return Error{ ErrorCode::InvalidArgument,
					      "mean-shape points " + std::to_string(j) + " and " +
					              std::to_string(i) + " coincide" };

	// The face region: the landmarks' convex hull (the reference frame's mask).
	std::vector<cv::Point2f> lmf;
	for (glm::dvec2 p : landmarks)
		lmf.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
	std::vector<int> hullIdx;
	cv::convexHull(lmf, hullIdx, false, false);
	std::vector<cv::Point2f> &hull = L.hull;
	for (int i : hullIdx)
		hull.push_back(lmf[static_cast<size_t>(i)]);
	const double hullArea = cv::contourArea(hull);
	if (hullArea <= 0)
		return Error{ ErrorCode::InvalidArgument,
			      "the mean shape's landmarks are collinear" };
	// A hexagonal grid of spacing h has h^2 sqrt(3)/2 of area per point.
	const double h = L.h = std::sqrt(hullArea / (options.faceVertices * std::sqrt(3.0) / 2));

	const auto nearLandmark = [&](glm::dvec2 p, double r) {
		for (glm::dvec2 l : landmarks)
			if (glm::distance(p, l) < r)
				return true;
		return false;
	};
	// Face points: the landmarks first (vertex i constrains landmark i), then the
	// hull's edges subdivided, then the grid inside.
	std::vector<glm::dvec2> &facePts = L.facePts;
	facePts = landmarks;
	for (size_t k = 0; k < hull.size(); ++k) {
		const glm::dvec2 a(hull[k].x, hull[k].y);
		const glm::dvec2 b(hull[(k + 1) % hull.size()].x, hull[(k + 1) % hull.size()].y);
		const int segments =
		        std::max(1, static_cast<int>(std::lround(glm::distance(a, b) / h)));
		for (int s = 1; s < segments; ++s) {
			const glm::dvec2 p = a + (b - a) * (static_cast<double>(s) / segments);
			if (!nearLandmark(p, 0.5 * h))
				facePts.push_back(p);
		}
	}
	const glm::dvec2 hullLo = L.hullLo = { scale * (minX - cx), -scale * (maxY - cy) };
	L.hullHi = { scale * (maxX - cx), -scale * (minY - cy) };
	for (glm::dvec2 p : hexGrid(hullLo, L.hullHi, h))
		if (polygonDistance(hull, p) >= 0.5 * h && !nearLandmark(p, 0.5 * h))
			facePts.push_back(p);
	return L;
}

// The head, sized from the face.
void sizeHead(Layout &L)
{
	// The head, sized from the face: the rim's width ~ head breadth, its top the
	// crown about one brow-to-chin height above the eyes, its bottom under the chin.
	const double yTop = L.yTop = L.hullHi.y, yBot = L.yBot = L.hullLo.y;
	const double H = L.H = yTop - yBot;
	double &yEye = L.yEye;
	yEye = yBot + 0.78 * H;
	if (L.pointScheme == "ibug68") {
		yEye = 0;
		for (size_t i = 36; i < 48; ++i)
			yEye += L.landmarks[i].y / 12;
	}
	Head &head = L.head;
	const double F = L.F;
	head.ex = 0.53 * F;
	const double top = yEye + 1.03 * H, bottom = yBot - 0.14 * H;
	head.ey = (top - bottom) / 2;
	head.yE = (top + bottom) / 2;
	head.depth = 0.6 * F;
	head.backDepth = 0.7 * F;
	// An unusual markup may put points where the rim would cut them off.
	for (int iter = 0; iter < 100; ++iter) {
		double worst = 0;
		for (const cv::Point2f &p : L.hull)
			worst = std::max(worst, head.s(p.x, p.y));
		if (worst <= 0.93)
			break;
		head.ex *= 1.05;
		head.ey *= 1.05;
	}
}

// The iBUG 68-point features (nose, eyes, brows, lips, chin) from the landmarks.
void placeFeatures(Layout &L)
{
	if (L.pointScheme != "ibug68")
		return;
	Features &feat = L.feat;
	const double F = L.F;
	{
		const auto lm = [&](size_t i) { return L.landmarks[i]; };
		const auto mean = [&](size_t a, size_t b) {
			glm::dvec2 m(0);
			for (size_t i = a; i <= b; ++i)
				m += lm(i);
			return m / static_cast<double>(b - a + 1);
		};
		feat.enabled = true;
		feat.bridge = lm(27);
		feat.tip = lm(30);
		feat.base = lm(33);
		feat.alaL = lm(31);
		feat.alaR = lm(35);
		feat.eyeL = mean(36, 41);
		feat.eyeR = mean(42, 47);
		feat.mouth = mean(48, 59);
		feat.chin = lm(8) + 0.35 * (lm(57) - lm(8));
		for (size_t i = 17; i < 27; ++i)
			feat.brows.push_back(lm(i));
		feat.noseWidth = std::max(glm::distance(lm(31), lm(35)), 0.05 * F);
		feat.eyeWidth = std::max(
		        0.5 * (glm::distance(lm(36), lm(39)) + glm::distance(lm(42), lm(45))),
		        0.05 * F);
		feat.mouthHalfWidth = std::max(glm::distance(lm(48), lm(54)) / 2, 0.05 * F);
		feat.mouthHeight = std::max(glm::distance(lm(51), lm(57)), 0.02 * F);
		feat.noseHeight = 0.15 * F;
		if (glm::distance(feat.bridge, feat.tip) < 1e-3 * F)
			feat.enabled = false;
	}
}

// The static colours: skin, the hairline round the head, the shirt.
void chooseColours(Layout &L)
{
	const AvatarOptions &options = L.options;
	L.skin = rgba(options.skinRgb);
	L.hair = rgba(options.hairRgb);
	L.shirt = rgba(options.shirtRgb);
	L.yHairFront = L.yTop + 0.25 * L.H;
	L.yHairSide = L.yEye + 0.2 * L.H;
	L.yHairBack = L.head.yE - 0.5 * L.head.ey;
}

// Rings of the head's surface from the rim inwards, and the points of the
// band between the face and the innermost ring.
Status ringHead(Layout &L)
{
	// Rings from the rim (s = 1, z = 0) inwards, equally spaced in the profile's
	// angle so equally spaced on the surface; the innermost one that stays clear
	// of the face hull bounds the triangulated front.
	const Head &head = L.head;
	const double h = L.h, F = L.F;
	const std::vector<cv::Point2f> &hull = L.hull;
	const double hb = L.hb = std::max(2 * h, 0.03 * F);
	double perimeter = 0;
	for (int i = 0; i < 720; ++i)
		perimeter += glm::distance(head.levelPoint(1, 2 * kPi * i / 720),
		                           head.levelPoint(1, 2 * kPi * (i + 1) / 720));
	const int K = L.K =
	        std::max(48, 4 * static_cast<int>(std::lround(perimeter / (1.4 * hb) / 4)));
	const double dAlpha = 1.4 * hb / head.depth;
	std::vector<std::vector<glm::dvec2>> &rings = L.rings;
	for (int k = 0;; ++k) {
		const double alpha = k * dAlpha;
		if (alpha >= kPi / 2)
			break;
		const double level = 1 - std::pow(std::sin(alpha), head.q);
		std::vector<glm::dvec2> ring(static_cast<size_t>(K));
		bool clear = true;
		for (int j = 0; j < K; ++j) {
			ring[static_cast<size_t>(j)] = head.levelPoint(level, 2 * kPi * j / K);
			clear = clear &&
			        polygonDistance(hull, ring[static_cast<size_t>(j)]) <= -0.75 * h;
		}
		if (!clear)
			break;
		rings.push_back(std::move(ring));
	}
	if (rings.empty())
		return Error{ ErrorCode::Internal, "avatar: the head's rim cuts the face" };
	const std::vector<glm::dvec2> &inner = rings.back();
	std::vector<cv::Point2f> innerPoly;
	for (glm::dvec2 p : inner)
		innerPoly.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));

	// Between the face hull and the innermost ring: a coarser grid (forehead,
	// temples, cheeks beyond the jaw line, the jaw's underside).
	std::vector<glm::dvec2> &bandPts = L.bandPts;
	{
		glm::dvec2 lo(1e9), hi(-1e9);
		for (glm::dvec2 p : inner) {
			lo = glm::min(lo, p);
			hi = glm::max(hi, p);
		}
		for (glm::dvec2 p : hexGrid(lo, hi, hb))
			if (polygonDistance(innerPoly, p) >= 0.6 * hb &&
			    polygonDistance(hull, p) <= -0.6 * hb)
				bandPts.push_back(p);
	}
	return {};
}

// The front, one Delaunay triangulation over face, band and the innermost ring.
// Returns the vertex index of the innermost ring's first point.
Result<size_t> buildFront(const Layout &L, Builder &b)
{
	// One Delaunay triangulation of the front inside the innermost ring: face and
	// band share the hull's vertices, so the seam cannot open.
	const std::vector<glm::dvec2> &inner = L.rings.back();
	const size_t numFace = L.facePts.size();
	const double h = L.h;
	std::vector<glm::dvec2> frontPts = L.facePts;
	frontPts.insert(frontPts.end(), L.bandPts.begin(), L.bandPts.end());
	const size_t innerStart = frontPts.size();
	frontPts.insert(frontPts.end(), inner.begin(), inner.end());
	ShapeVector xy(static_cast<Eigen::Index>(2 * frontPts.size()));
	for (size_t i = 0; i < frontPts.size(); ++i) {
		// In units of the grid spacing: Subdiv2D's tolerances suit such numbers.
		xy[static_cast<Eigen::Index>(2 * i)] = frontPts[i].x / h;
		xy[static_cast<Eigen::Index>(2 * i + 1)] = frontPts[i].y / h;
	}
	// The innermost ring is the points' convex hull: mending its gaps closes
	// the front up to the ring.
	Result<Triangulation> tri = Triangulation::delaunay(xy, Triangulation::HullGaps::Mend);
	if (!tri)
		return tri.error().withContext("avatar front triangulation");

	for (size_t i = 0; i < frontPts.size(); ++i) {
		const glm::dvec3 p(frontPts[i], L.frontZ(frontPts[i]));
		b.add(p, i < numFace ? L.skin : L.headColour(p), i < numFace);
	}
	for (const Triangulation::Triangle &t : tri->triangles())
		b.triangleCcwXy(static_cast<uint32_t>(t[0]), static_cast<uint32_t>(t[1]),
		                static_cast<uint32_t>(t[2]));
	return innerStart;
}

// The rings outwards to the rim, as quads. Returns the rim's vertices.
std::vector<uint32_t> buildSides(const Layout &L, Builder &b, size_t innerStart)
{
	// The rings outwards to the rim, as quads.
	const int K = L.K;
	const std::vector<std::vector<glm::dvec2>> &rings = L.rings;
	std::vector<uint32_t> prev(static_cast<size_t>(K));
	for (int j = 0; j < K; ++j)
		prev[static_cast<size_t>(j)] =
		        static_cast<uint32_t>(innerStart + static_cast<size_t>(j));
	for (size_t r = rings.size() - 1; r-- > 0;) {
		std::vector<uint32_t> cur(static_cast<size_t>(K));
		for (int j = 0; j < K; ++j) {
			const glm::dvec2 q = rings[r][static_cast<size_t>(j)];
			const glm::dvec3 p(q, r == 0 ? 0.0 : L.frontZ(q));
			cur[static_cast<size_t>(j)] = b.add(p, L.headColour(p), false);
		}
		for (int j = 0; j < K; ++j) {
			const size_t j1 = static_cast<size_t>((j + 1) % K),
			             j0 = static_cast<size_t>(j);
			b.triangleCcwXy(cur[j0], cur[j1], prev[j1]);
			b.triangleCcwXy(cur[j0], prev[j1], prev[j0]);
		}
		prev = std::move(cur);
	}
	return prev;
}

// The back of the skull: the rim shrunk towards a pole behind it.
void buildBack(const Layout &L, Builder &b, std::vector<uint32_t> prev)
{
	// The back of the skull: the rim shrunk towards a pole behind it.
	const Head &head = L.head;
	const int K = L.K;
	const double hb = L.hb;
	{
		const glm::dvec3 centre(0, head.yE, 0);
		const int rows = std::max(
		        6, static_cast<int>(std::ceil(kPi / 2 * head.backDepth / (2 * hb))));
		for (int m = 1; m < rows; ++m) {
			const double phi = kPi / 2 * m / rows;
			std::vector<uint32_t> cur(static_cast<size_t>(K));
			for (int j = 0; j < K; ++j) {
				const glm::dvec2 rim = L.rings[0][static_cast<size_t>(j)];
				const glm::dvec3 p(rim.x * std::cos(phi),
				                   head.yE + (rim.y - head.yE) * std::cos(phi),
				                   -head.backDepth * std::sin(phi));
				cur[static_cast<size_t>(j)] = b.add(p, L.headColour(p), false);
			}
			for (int j = 0; j < K; ++j) {
				const size_t j1 = static_cast<size_t>((j + 1) % K),
				             j0 = static_cast<size_t>(j);
				b.triangleOutward(prev[j0], prev[j1], cur[j1], centre);
				b.triangleOutward(prev[j0], cur[j1], cur[j0], centre);
			}
			prev = std::move(cur);
		}
		const glm::dvec3 poleP(0, head.yE, -head.backDepth);
		const uint32_t pole = b.add(poleP, L.headColour(poleP), false);
		for (int j = 0; j < K; ++j)
			b.triangleOutward(prev[static_cast<size_t>(j)],
			                  prev[static_cast<size_t>((j + 1) % K)], pole, centre);
	}
}

// Neck and shoulders.
void buildBust(const Layout &L, Builder &b)
{
	// Neck and shoulders: superelliptic sections lofted through key sections
	// (height, half-width, half-depth, centre depth, exponent), from inside the
	// skull down to the chest.
	const Head &head = L.head;
	const double F = L.F, H = L.H, yBot = L.yBot, hb = L.hb;
	const int K = L.K;
	const glm::vec4 skin = L.skin, shirt = L.shirt;
	{
		const std::array<double, 7> ky = { head.yE - 0.5 * head.ey, yBot - 0.45 * H,
			                           yBot - 0.65 * H,         yBot - 0.80 * H,
			                           yBot - 0.95 * H,         yBot - 1.20 * H,
			                           yBot - 2.00 * H };
		const std::array<double, 7> ka = { 0.36 * F, 0.38 * F, 0.42 * F, 0.85 * F,
			                           1.30 * F, 1.48 * F, 1.42 * F };
		const std::array<double, 7> kb = { 0.38 * F, 0.40 * F, 0.42 * F, 0.55 * F,
			                           0.66 * F, 0.72 * F, 0.75 * F };
		const std::array<double, 7> kz = { -0.08 * F, -0.10 * F, -0.12 * F, -0.15 * F,
			                           -0.16 * F, -0.16 * F, -0.16 * F };
		const std::array<double, 7> kp = { 2.0, 2.0, 2.2, 2.6, 3.0, 3.0, 3.0 };
		// Sections equally spaced along the profile (half-width against height).
		constexpr int kSamples = 600;
		std::vector<double> arc(kSamples + 1, 0.0);
		for (int i = 1; i <= kSamples; ++i) {
			const double t0 = 6.0 * (i - 1) / kSamples, t1 = 6.0 * i / kSamples;
			arc[static_cast<size_t>(i)] =
			        arc[static_cast<size_t>(i - 1)] +
			        std::hypot(catmullRom(ky, t1) - catmullRom(ky, t0),
			                   catmullRom(ka, t1) - catmullRom(ka, t0));
		}
		const int sections =
		        std::max(8, static_cast<int>(std::lround(arc.back() / (2.5 * hb))));
		const int around = std::max(32, 8 * static_cast<int>(std::lround(K * 0.7 / 8)));
		std::vector<uint32_t> above;
		glm::dvec3 aboveCentre(0);
		for (int s = 0; s <= sections; ++s) {
			const double target = arc.back() * s / sections;
			const size_t i = static_cast<size_t>(
			        std::lower_bound(arc.begin(), arc.end(), target) - arc.begin());
			const double t =
			        6.0 * static_cast<double>(std::min<size_t>(i, kSamples)) / kSamples;
			const double y = catmullRom(ky, t), a = catmullRom(ka, t),
			             d = catmullRom(kb, t), zc = catmullRom(kz, t),
			             p = catmullRom(kp, t);
			const glm::dvec3 centre(0, y, zc);
			std::vector<uint32_t> cur(static_cast<size_t>(around));
			for (int j = 0; j < around; ++j) {
				const double th = 2 * kPi * j / around, c = std::cos(th),
				             sn = std::sin(th);
				const glm::dvec3 q(a * sgn(c) * std::pow(std::abs(c), 2 / p), y,
				                   zc + d * sgn(sn) *
				                                   std::pow(std::abs(sn), 2 / p));
				// The collar dips at the front.
				const double collar = yBot - 0.62 * H - 0.2 * H * std::max(0.0, sn);
				const float w = static_cast<float>(smoothstep(
				        collar - kSoftEdge * H, collar + kSoftEdge * H, y));
				cur[static_cast<size_t>(j)] =
				        b.add(q, glm::mix(shirt, skin, w), false);
			}
			if (!above.empty()) {
				const glm::dvec3 mid = (centre + aboveCentre) / 2.0;
				for (int j = 0; j < around; ++j) {
					const size_t j1 = static_cast<size_t>((j + 1) % around);
					const size_t j0 = static_cast<size_t>(j);
					b.triangleOutward(above[j0], above[j1], cur[j1], mid);
					b.triangleOutward(above[j0], cur[j1], cur[j0], mid);
				}
			}
			above = std::move(cur);
			aboveCentre = centre;
		}
		// Close the bottom (below any sensible framing, but a closed bust).
		const uint32_t bottomCentre = b.add(aboveCentre, shirt, false);
		for (int j = 0; j < around; ++j)
			b.triangleOutward(above[static_cast<size_t>(j)],
			                  above[static_cast<size_t>((j + 1) % around)],
			                  bottomCentre, aboveCentre + glm::dvec3(0, 0.1 * F, 0));
	}
}

} // namespace

Result<AvatarMesh> generateAvatar(const ShapeVector &referenceMean, cv::Size referenceSize,
                                  const std::string &pointScheme, const AvatarOptions &options)
{
	Result<Layout> layout = placeFace(referenceMean, referenceSize, pointScheme, options);
	if (!layout)
		return layout.error();
	Layout &L = *layout;
	sizeHead(L);
	placeFeatures(L);
	chooseColours(L);
	if (Status s = ringHead(L); !s)
		return s.error();
	Builder b;
	Result<size_t> innerStart = buildFront(L, b);
	if (!innerStart)
		return innerStart.error();
	buildBack(L, b, buildSides(L, b, *innerStart));
	buildBust(L, b);

	AvatarMesh mesh;
	mesh.positions = std::move(b.positions);
	mesh.colours = std::move(b.colours);
	mesh.face = std::move(b.face);
	mesh.indices = std::move(b.indices);
	mesh.landmarkVertex.resize(static_cast<size_t>(L.n));
	for (Eigen::Index i = 0; i < L.n; ++i)
		mesh.landmarkVertex[static_cast<size_t>(i)] = static_cast<int32_t>(i);
	mesh.pointScheme = pointScheme;
	mesh.normals = computeVertexNormals(mesh);
	if (Status s = mesh.validate("the generated avatar"); !s)
		return s.error();
	TH_LOG(AvatarGenerator, Debug)
	        << "avatar: " << mesh.numVertices() << " vertices (" << L.facePts.size()
	        << " face), " << mesh.numTriangles() << " triangles";
	return mesh;
}

} // namespace th
