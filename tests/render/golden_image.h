#pragma once

// Golden-image checks for the renderer tests: a picture against a committed
// reference in tests/render/data/, within a PSNR bound; TH_UPDATE_GOLDEN=1
// rewrites the reference instead (and skips the test, saying so).

#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "platform/file.h"

namespace th::test {

// llvmpipe is deterministic for one Mesa version; the bound absorbs the small
// differences between Mesa builds (and a GPU's rasteriser).
inline constexpr double kGoldenPsnr = 35.0;

inline void expectMatchesGolden(const cv::Mat &out, const std::string &name,
                                const std::string &renderer)
{
	const fs::path golden = fs::path(TH_SOURCE_DIR) / "tests/render/data" / name;
	const char *update = std::getenv("TH_UPDATE_GOLDEN");
	if (update && std::string(update) == "1") {
		std::vector<uint8_t> png;
		ASSERT_TRUE(cv::imencode(".png", out, png));
		ASSERT_TRUE(createDirectories(golden.parent_path()).ok());
		ASSERT_TRUE(writeFileAtomic(golden,
		                            std::string_view(reinterpret_cast<char *>(png.data()),
		                                             png.size()))
		                    .ok());
		GTEST_SKIP() << "rewrote " << golden << " (" << renderer << ")";
	}
	const cv::Mat reference = cv::imread(golden.string(), cv::IMREAD_COLOR);
	ASSERT_FALSE(reference.empty())
	        << golden << " is missing: run with TH_UPDATE_GOLDEN=1 to make it";
	ASSERT_EQ(reference.size(), out.size());
	const double psnr = cv::PSNR(out, reference);
	EXPECT_GE(psnr, kGoldenPsnr)
	        << "against " << golden << " on " << renderer << "; TH_UPDATE_GOLDEN=1 rewrites it";
}

} // namespace th::test
