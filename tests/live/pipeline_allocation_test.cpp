// The live pipeline allocates nothing per frame in steady state: a counting
// global operator new (this executable only, every thread) around 40 frames
// through capture, tracking, rendering and a sink, after 20 frames have let every
// stage size its buffers. What the C libraries below (Mesa's llvmpipe, libc)
// allocate with malloc is not operator new and is not counted.

#include <gtest/gtest.h>

#include "counting_allocator.h"
#include "live/live_pipeline.h"
#include "render/egl_context.h"
#include "scripted_source.h"

namespace th {
namespace {

constexpr int64_t kWarmUp = 20;
constexpr int64_t kCounted = 40;

// Paces the source and switches the count on and off; allocates nothing.
class CountingSink : public LiveSink
{
public:
	explicit CountingSink(test::Gate &gate) : gate_(gate) {}
	const std::string &name() const override { return name_; }
	Status consume(const OutputFrame &f) override
	{
		if (f.index == kWarmUp)
			test::startCountingAllocations(test::AllocationScope::AllThreads);
		if (f.index == kWarmUp + kCounted)
			test::stopCountingAllocations();
		gate_.consumed(f.index);
		return {};
	}

private:
	test::Gate &gate_;
	std::string name_ = "count";
};

TEST(LivePipelineAllocation, NoneInSteadyState)
{
	if (Result<std::unique_ptr<EglContext>> ctx = EglContext::create(); !ctx)
		GTEST_SKIP() << ctx.error().message();
	test::Gate gate;
	const FaceModel &model = test::syntheticModel();
	auto source = std::make_unique<test::ScriptedSource>(
	        gate, test::SourceScript{ .frames = kWarmUp + kCounted + 5 });
	std::vector<std::unique_ptr<LiveSink>> sinks;
	sinks.push_back(std::make_unique<CountingSink>(gate));
	LiveOptions o;
	o.avatar.render.width = 64;
	o.avatar.render.height = 48;
	o.layout = LiveLayout::SideBySide;
	o.smooth = true;
	Result<std::unique_ptr<LivePipeline>> p =
	        LivePipeline::create(model, std::move(source), nullptr, std::move(sinks), o);
	ASSERT_TRUE(p);
	ASSERT_TRUE((*p)->start());
	ASSERT_TRUE((*p)->wait());
	test::stopCountingAllocations();
	EXPECT_EQ((*p)->stats().counters().framesOut,
	          static_cast<uint64_t>(kWarmUp + kCounted + 5));
	EXPECT_EQ(test::countedAllocations(), 0)
	        << "operator new calls in " << kCounted << " frames";
}

} // namespace
} // namespace th
