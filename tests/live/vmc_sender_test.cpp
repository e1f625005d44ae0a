#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <lo/lo.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "live/vmc_sender.h"
#include "vmc_receiver.h"

namespace th {
namespace {

using namespace std::chrono_literals;
using test::Received;
using test::Receiver;

VmcFrame frame(double seconds, double roll, float jaw)
{
	VmcFrame f;
	f.seconds = seconds;
	f.rollRadians = roll;
	f.blendshapes[Blendshape::JawOpen] = jaw;
	f.blendshapes[Blendshape::EyeBlinkLeft] = 0.75f;
	return f;
}

TEST(VmcSender, ABundlePerFrameWithPoseAndBlendshapes)
{
	Receiver receiver;
	ASSERT_TRUE(receiver.ok());
	auto sender = VmcSender::open("127.0.0.1:" + std::to_string(receiver.port()));
	ASSERT_TRUE(sender.ok()) << sender.error().message();
	ASSERT_TRUE((*sender)->send(frame(1.5, 0.2, 0.25f)));
	ASSERT_TRUE((*sender)->send(frame(1.54, -0.1, 0.5f)));
	ASSERT_TRUE(receiver.waitForBundles(2));
	EXPECT_EQ(receiver.bundlesStarted(), 2);
	EXPECT_EQ((*sender)->sent(), 2u);
	EXPECT_EQ((*sender)->failed(), 0u);

	const std::vector<Received> got = receiver.messages();
	const size_t perBundle = 4 + kNumBlendshapes + 1;
	ASSERT_EQ(got.size(), 2 * perBundle);
	for (size_t b = 0; b < 2; ++b) {
		const Received *m = &got[b * perBundle];
		EXPECT_EQ(m[0].path, "/VMC/Ext/OK");
		EXPECT_EQ(m[0].types, "i");
		EXPECT_EQ(m[0].numbers.at(0), 1.0);
		EXPECT_EQ(m[1].path, "/VMC/Ext/T");
		EXPECT_FLOAT_EQ(static_cast<float>(m[1].numbers.at(0)), b == 0 ? 1.5f : 1.54f);
		EXPECT_EQ(m[2].path, "/VMC/Ext/Root/Pos");
		EXPECT_EQ(m[2].types, "sfffffff");
		EXPECT_EQ(m[3].path, "/VMC/Ext/Bone/Pos");
		ASSERT_EQ(m[3].types, "sfffffff");
		EXPECT_EQ(m[3].strings.at(0), "Head");
		const double roll = b == 0 ? 0.2 : -0.1;
		EXPECT_NEAR(m[3].numbers[3], 0.0, 1e-7);
		EXPECT_NEAR(m[3].numbers[4], 0.0, 1e-7);
		EXPECT_NEAR(m[3].numbers[5], std::sin(roll / 2), 1e-6);
		EXPECT_NEAR(m[3].numbers[6], std::cos(roll / 2), 1e-6);
		for (int i = 0; i < kNumBlendshapes; ++i) {
			const Received &v = m[4 + i];
			EXPECT_EQ(v.path, "/VMC/Ext/Blend/Val");
			ASSERT_EQ(v.types, "sf");
			const auto s = static_cast<Blendshape>(i);
			EXPECT_EQ(v.strings.at(0), blendshapeName(s));
			const double want = s == Blendshape::JawOpen        ? (b == 0 ? 0.25 : 0.5)
			                    : s == Blendshape::EyeBlinkLeft ? 0.75
			                                                    : 0.0;
			EXPECT_EQ(v.numbers.at(0), want) << blendshapeName(s);
		}
		EXPECT_EQ(m[perBundle - 1].path, "/VMC/Ext/Blend/Apply");
		EXPECT_EQ(m[perBundle - 1].types, "");
	}
}

// A port nobody listens on: the kernel refuses the datagrams (ICMP port
// unreachable on the loopback), the sender counts them and carries on.
TEST(VmcSender, AnAbsentReceiverIsCountedNotFatal)
{
	const int probe = ::socket(AF_INET, SOCK_DGRAM, 0);
	ASSERT_GE(probe, 0);
	sockaddr_in a{};
	a.sin_family = AF_INET;
	a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	ASSERT_EQ(::bind(probe, reinterpret_cast<sockaddr *>(&a), sizeof(a)), 0);
	socklen_t len = sizeof(a);
	ASSERT_EQ(::getsockname(probe, reinterpret_cast<sockaddr *>(&a), &len), 0);
	const int port = ntohs(a.sin_port);
	::close(probe);

	auto sender = VmcSender::open("127.0.0.1:" + std::to_string(port));
	ASSERT_TRUE(sender.ok()) << sender.error().message();
	for (int i = 0; i < 20; ++i)
		(*sender)->send(frame(i / 30.0, 0.0, 0.1f));
	EXPECT_EQ((*sender)->sent() + (*sender)->failed(), 20u);
	EXPECT_GT((*sender)->failed(), 0u);
	EXPECT_TRUE((*sender)->lastErrno() == 0 || (*sender)->lastErrno() == ECONNREFUSED);
}

TEST(VmcSender, MalformedDestinationsAreErrors)
{
	for (const char *bad : { "", "localhost", ":39539", "127.0.0.1:", "127.0.0.1:0",
	                         "127.0.0.1:70000", "127.0.0.1:39a39" }) {
		auto s = VmcSender::open(bad);
		ASSERT_FALSE(s.ok()) << bad;
		EXPECT_EQ(s.error().code(), ErrorCode::InvalidArgument) << bad;
		EXPECT_NE(s.error().message().find("HOST:PORT"), std::string::npos);
	}
	auto unresolved = VmcSender::open("no-such-host.invalid:39539");
	ASSERT_FALSE(unresolved.ok());
	EXPECT_EQ(unresolved.error().code(), ErrorCode::NotFound);
}

} // namespace
} // namespace th
