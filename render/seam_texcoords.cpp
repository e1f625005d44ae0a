#include "render/seam_texcoords.h"

namespace th {

std::vector<glm::vec2> seamTexcoords(const AvatarMesh &mesh,
                                     const std::vector<glm::vec2> &faceTexcoords)
{
	const size_t n = mesh.positions.size();
	std::vector<glm::vec2> uv(n, glm::vec2(0.0f));
	std::vector<int> count(n, 0);
	for (size_t v = 0; v < n; ++v)
		if (mesh.face[v])
			uv[v] = faceTexcoords[v];
	for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
		for (int a = 0; a < 3; ++a) {
			const uint32_t v = mesh.indices[t + static_cast<size_t>(a)];
			if (mesh.face[v])
				continue;
			for (int b = 0; b < 3; ++b) {
				const uint32_t w = mesh.indices[t + static_cast<size_t>(b)];
				if (mesh.face[w]) {
					uv[v] += faceTexcoords[w];
					++count[v];
				}
			}
		}
	for (size_t v = 0; v < n; ++v)
		if (!mesh.face[v] && count[v])
			uv[v] /= static_cast<float>(count[v]);
	return uv;
}

} // namespace th
