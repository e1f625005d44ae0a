// Every platform writer survives a write that fails part-way: the
// error names the file and the fault, the earlier file is intact and no
// temporary file is left.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "platform/array_file.h"
#include "platform/file.h"
#include "platform/frames_csv.h"
#include "platform/htk_label.h"
#include "platform/landmarks_csv.h"
#include "platform/pts.h"
#include "platform/wav.h"
#include "temp_dir.h"
#include "write_faults.h"

namespace th {
namespace {

using test::checkWriteFaults;

TEST(WriteFaults, WriteFileAtomic)
{
	test::TempDir dir;
	const std::string text(20000, 'x');
	checkWriteFaults(dir / "out.txt",
	                 [&](const fs::path &p) { return writeFileAtomic(p, text); });
}

TEST(WriteFaults, ArrayFile)
{
	test::TempDir dir;
	std::vector<float> values(5000);
	for (size_t i = 0; i < values.size(); ++i)
		values[i] = static_cast<float>(i) * 0.5f;
	ArrayFileWriter writer("THTEST01", 1);
	writer.meta()["what"] = "a test";
	writer.add("values", values, { 50, 100 });
	checkWriteFaults(dir / "model.thm", [&](const fs::path &p) { return writer.write(p); });
}

TEST(WriteFaults, FramesCsv)
{
	test::TempDir dir;
	std::vector<int64_t> times(2000);
	for (size_t i = 0; i < times.size(); ++i)
		times[i] = static_cast<int64_t>(i) * 40'000'000;
	checkWriteFaults(dir / "frames.csv",
	                 [&](const fs::path &p) { return writeFramesCsv(p, times); });
}

TEST(WriteFaults, LandmarksCsv)
{
	test::TempDir dir;
	LandmarkTable table;
	table.numPoints = 68;
	for (int64_t f = 0; f < 50; ++f) {
		table.frame.push_back(f);
		for (int i = 0; i < 2 * table.numPoints; ++i)
			table.xy.push_back(100.0 + std::sin(static_cast<double>(f + i)));
		table.confidence.push_back(0.9);
	}
	checkWriteFaults(dir / "landmarks.csv",
	                 [&](const fs::path &p) { return writeLandmarksCsv(p, table); });
}

TEST(WriteFaults, HtkLabels)
{
	test::TempDir dir;
	std::vector<Label> labels;
	for (int64_t i = 0; i < 400; ++i)
		labels.push_back({ i * 100000, (i + 1) * 100000, i % 2 ? "aa" : "sil" });
	checkWriteFaults(dir / "phones.lab",
	                 [&](const fs::path &p) { return writeHtkLabels(p, labels); });
}

TEST(WriteFaults, Pts)
{
	test::TempDir dir;
	std::vector<double> xy(2 * 68);
	for (size_t i = 0; i < xy.size(); ++i)
		xy[i] = 10.0 + static_cast<double>(i);
	checkWriteFaults(dir / "frame.pts", [&](const fs::path &p) { return writePts(p, xy); });
}

TEST(WriteFaults, Wav)
{
	test::TempDir dir;
	AudioClip clip;
	clip.sampleRate = 16000;
	clip.channels = 1;
	clip.samples.resize(16000);
	for (size_t i = 0; i < clip.samples.size(); ++i)
		clip.samples[i] =
		        static_cast<int16_t>(1000.0 * std::sin(0.05 * static_cast<double>(i)));
	checkWriteFaults(dir / "audio.wav", [&](const fs::path &p) { return writeWav(p, clip); });
}

} // namespace
} // namespace th
