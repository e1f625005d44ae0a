#include "tracking/framing_check.h"

namespace th {

std::string framingWarning(const std::vector<FaceBox> &boxes, cv::Size size,
                           const FramingOptions &options)
{
	if (boxes.empty())
		return "no face in the frame";
	const FaceBox &b = boxes.front();
	const double mx = options.edgeMargin * size.width;
	const double my = options.edgeMargin * size.height;
	std::string edges;
	auto add = [&edges](const char *edge) {
		edges += edges.empty() ? "" : " and ";
		edges += edge;
	};
	if (b.x < mx)
		add("left");
	if (b.x + b.width > size.width - mx)
		add("right");
	if (b.y < my)
		add("top");
	if (b.y + b.height > size.height - my)
		add("bottom");
	if (edges.empty())
		return {};
	return "the face is at the " + edges + " edge of the frame";
}

} // namespace th
