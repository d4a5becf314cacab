#include <gtest/gtest.h>

#include <array>
#include <cstddef>

#include "marq/base/error.h"
#include "marq/link/frame.h"
#include "marq/link/handshake.h"

using namespace marq::link;

namespace {

std::array<std::byte, 64> frameWith(const FrameHeader& h) {
    std::array<std::byte, 64> out{};
    encodeHeader(h, out);
    return out;
}

}  // namespace

TEST(LinkFrame, HeaderRoundTripsEveryField) {
    FrameHeader h;
    h.type = FrameType::Data;
    h.flags = kFlagMore;
    h.seq = 0x01020304;
    h.ack = 0xa0b0c0d0;
    h.window = 0x1234;
    h.payloadBytes = 48;
    const auto bytes = frameWith(h);
    const auto back = decodeHeader(std::span(bytes).first(kFrameHeaderBytes + 48));
    ASSERT_TRUE(back);
    EXPECT_EQ(back->type, FrameType::Data);
    EXPECT_EQ(back->flags, kFlagMore);
    EXPECT_EQ(back->seq, 0x01020304u);
    EXPECT_EQ(back->ack, 0xa0b0c0d0u);
    EXPECT_EQ(back->window, 0x1234);
    EXPECT_EQ(back->payloadBytes, 48);
    // Little-endian on the wire, whatever the host.
    EXPECT_EQ(bytes[4], std::byte{0x04});
    EXPECT_EQ(bytes[7], std::byte{0x01});
}

TEST(LinkFrame, MalformedFramesAreRefused) {
    FrameHeader h;
    h.seq = 7;
    h.payloadBytes = 10;
    auto bytes = frameWith(h);
    const auto whole = std::span<const std::byte>(bytes).first(kFrameHeaderBytes + 10);
    EXPECT_TRUE(decodeHeader(whole));
    EXPECT_FALSE(decodeHeader(whole.first(kFrameHeaderBytes + 9))) << "length mismatch";
    EXPECT_FALSE(decodeHeader(whole.first(10))) << "shorter than a header";
    bytes[0] = std::byte{2};
    EXPECT_FALSE(decodeHeader(whole)) << "another version";
    bytes[0] = std::byte{kFrameVersion};
    bytes[2] = std::byte{0x80};
    EXPECT_FALSE(decodeHeader(whole)) << "unknown flag";
    bytes[2] = std::byte{0};
    bytes[1] = std::byte{9};
    EXPECT_FALSE(decodeHeader(whole)) << "unknown type";

    FrameHeader zero;
    zero.seq = 0;
    const auto zeroBytes = frameWith(zero);
    EXPECT_FALSE(decodeHeader(std::span(zeroBytes).first(kFrameHeaderBytes)))
        << "a Data frame numbered 0";
    FrameHeader ack;
    ack.type = FrameType::Ack;
    ack.seq = 3;
    const auto ackBytes = frameWith(ack);
    EXPECT_FALSE(decodeHeader(std::span(ackBytes).first(kFrameHeaderBytes))) << "a numbered Ack";
}

TEST(LinkHandshake, HelloWelcomeRefuseRoundTrip) {
    std::array<std::byte, kMinFrameBytes + 64> out{};
    Hello hello{"handheld-7", 0x1122334455667788ULL, 41, 17, 512, 64};
    std::size_t n = encodeHandshake(hello, out);
    auto back = decodeHandshake(std::span(out).first(n));
    ASSERT_TRUE(back && std::holds_alternative<Hello>(*back));
    const Hello& h = std::get<Hello>(*back);
    EXPECT_EQ(h.handheld, "handheld-7");
    EXPECT_EQ(h.epoch, 0x1122334455667788ULL);
    EXPECT_EQ(h.upAcked, 41u);
    EXPECT_EQ(h.downDelivered, 17u);
    EXPECT_EQ(h.frameBytes, 512);
    EXPECT_EQ(h.window, 64);

    n = encodeHandshake(Welcome{40, 18, 64, true}, out);
    back = decodeHandshake(std::span(out).first(n));
    ASSERT_TRUE(back && std::holds_alternative<Welcome>(*back));
    EXPECT_EQ(std::get<Welcome>(*back).upDelivered, 40u);
    EXPECT_EQ(std::get<Welcome>(*back).downNext, 18u);
    EXPECT_TRUE(std::get<Welcome>(*back).resumed);

    n = encodeHandshake(Refuse{"not provisioned"}, out);
    back = decodeHandshake(std::span(out).first(n));
    ASSERT_TRUE(back && std::holds_alternative<Refuse>(*back));
    EXPECT_EQ(std::get<Refuse>(*back).reason, "not provisioned");
    EXPECT_LE(n, kMinFrameBytes);
}

TEST(LinkHandshake, NamesThatAreNoDeviceNamesAreRefused) {
    std::array<std::byte, kMinFrameBytes + 64> out{};
    EXPECT_THROW(encodeHandshake(Hello{"a/b", 1, 0, 0, 512, 64}, out), marq::Error);
    EXPECT_THROW(encodeHandshake(Hello{std::string(65, 'x'), 1, 0, 0, 512, 64}, out), marq::Error);
    // A forged frame with a slash in the name is no Hello.
    const std::size_t n = encodeHandshake(Hello{"abc", 1, 0, 0, 512, 64}, out);
    out[n - 2] = std::byte{'/'};
    EXPECT_FALSE(decodeHandshake(std::span(out).first(n)));
    EXPECT_TRUE(validHandheldName("kiosk_1-b"));
    EXPECT_FALSE(validHandheldName(""));
}
