#pragma once

// Shared by the mesh tests: the fixture talker's 68-point face laid out as a
// model's reference frame, and a tiny hand-made avatar for the file tests.

#include <algorithm>
#include <array>

#include <opencv2/core.hpp>

#include "fixtures/face/face_geometry.h"
#include "render/avatar_mesh.h"
#include "tracking/similarity_transform.h"

namespace th::test {

// The fixture face at rest (lips slightly apart) at `pixelsPerUnit` reference
// pixels per inter-ocular distance, in a frame of its bounding box plus a margin:
// what FaceModel::warp() holds for a model trained on the fixture corpus.
inline ShapeVector fixtureMeanShape(cv::Size &size, double pixelsPerUnit = 60.0)
{
	FaceGeometry geometry(cv::Size(360, 288));
	std::array<cv::Point2d, FaceShape::kNumPoints> pts;
	MouthInterior mouth;
	geometry.computeFaceUnits(FaceGeometry::referenceArticulation(), 0.0, pts, mouth);
	double minX = 1e9, minY = 1e9, maxX = -1e9, maxY = -1e9;
	for (const cv::Point2d &p : pts) {
		minX = std::min(minX, p.x);
		minY = std::min(minY, p.y);
		maxX = std::max(maxX, p.x);
		maxY = std::max(maxY, p.y);
	}
	constexpr double kMargin = 2;
	ShapeVector shape(2 * FaceShape::kNumPoints);
	for (int i = 0; i < FaceShape::kNumPoints; ++i) {
		shape[2 * i] = (pts[static_cast<size_t>(i)].x - minX) * pixelsPerUnit + kMargin;
		shape[2 * i + 1] = (pts[static_cast<size_t>(i)].y - minY) * pixelsPerUnit + kMargin;
	}
	size = cv::Size(static_cast<int>((maxX - minX) * pixelsPerUnit + 2 * kMargin + 1),
	                static_cast<int>((maxY - minY) * pixelsPerUnit + 2 * kMargin + 1));
	return shape;
}

// A 4 x 3 grid of vertices and 12 triangles; the left two columns are face;
// landmarks 0, 1, 2 constrain vertices 1, 4, 5.
inline AvatarMesh tinyMesh()
{
	AvatarMesh m;
	for (int y = 0; y < 3; ++y)
		for (int x = 0; x < 4; ++x) {
			m.positions.emplace_back(0.1f * x, 0.1f * y,
			                         0.01f * static_cast<float>(x * y));
			m.normals.emplace_back(0.0f, 0.0f, 1.0f);
			m.colours.emplace_back(0.25f * x, 0.5f * y, 0.5f, 1.0f);
			m.face.push_back(x < 2 ? 1 : 0);
		}
	for (uint32_t y = 0; y < 2; ++y)
		for (uint32_t x = 0; x < 3; ++x) {
			const uint32_t v = 4 * y + x;
			for (uint32_t i : { v, v + 1, v + 5, v, v + 5, v + 4 })
				m.indices.push_back(i);
		}
	m.landmarkVertex = { 1, 4, 5 };
	m.pointScheme = "test3";
	return m;
}

} // namespace th::test
