#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "marq/base/error.h"
#include "marq/net/wire.h"

namespace marq::net {
namespace {

using ::testing::HasSubstr;

std::vector<Operation> sampleOperations() {
    return {
        {OpKind::GetElement, "/Game/Player", false, {}, {}, {}},
        {OpKind::AddElement,
         "/Game/Player[@name='ann']/Inventory",
         true,
         {},
         "<Item kind=\"map\"/>",
         {}},
        {OpKind::UpdateAttribute, "//Key[@id='gate']/@holder", false, {}, "ann", {"none", ""}},
        {OpKind::AddAttribute, "//Player", false, "team", std::string("r\0ed", 4), {}},
        {OpKind::InvokeScript, {}, false, "checkGameWon", {}, {}},
    };
}

template <typename F>
std::string errorOf(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(Wire, OperationRoundTrip) {
    for (const Operation& op : sampleOperations()) {
        const std::string bytes = encodeOperation(op);
        EXPECT_EQ(decodeOperation(bytes), op) << opKindName(op.kind);
    }
}

TEST(Wire, BatchRoundTrip) {
    const std::vector<Operation> ops = sampleOperations();
    EXPECT_EQ(decodeBatch(encodeBatch(ops)), ops);
    EXPECT_TRUE(decodeBatch(encodeBatch({})).empty());
}

TEST(Wire, ResultRoundTrip) {
    const Result r{Status::ConditionFailed, "//Key/@holder is \"ann\"", {"a", "", "<X/>"}, 7};
    EXPECT_EQ(decodeResult(encodeResult(r)), r);
    const Result ok;
    EXPECT_EQ(decodeResult(encodeResult(ok)), ok);
}

TEST(Wire, IsCompact) {
    const Operation op{OpKind::UpdateAttribute, "/G/@a", false, {}, "1", {}};
    // tag, version, kind, flags, three strings, one list: 2+2+4*4 bytes of framing.
    EXPECT_EQ(encodeOperation(op).size(), 20U + op.xpath.size() + op.value.size());
}

TEST(Wire, EveryTruncationIsRejected) {
    const std::string bytes = encodeBatch(sampleOperations());
    for (std::size_t n = 0; n < bytes.size(); ++n) {
        EXPECT_THROW(decodeBatch(std::string_view(bytes).substr(0, n)), Error) << n;
    }
}

TEST(Wire, ErrorsNameTheByte) {
    std::string bytes = encodeOperation(sampleOperations()[1]);
    EXPECT_THAT(errorOf([&] { decodeOperation(bytes.substr(0, 10)); }),
                HasSubstr("operation message: byte 8: truncated"));
    bytes[2] = 42;
    EXPECT_THAT(errorOf([&] { decodeOperation(bytes); }),
                HasSubstr("byte 2: unknown operation kind 42"));
    const std::string good = encodeOperation(sampleOperations()[0]);
    EXPECT_THAT(errorOf([&] { decodeOperation(good + "x"); }), HasSubstr("1 trailing bytes"));
    EXPECT_THAT(errorOf([&] { decodeResult(good); }), HasSubstr("expected tag 'R'"));
}

TEST(Wire, OversizedInputIsRejected) {
    Operation big{OpKind::AddElement, "/G", false, {}, std::string(kMaxMessageBytes, 'x'), {}};
    EXPECT_THAT(errorOf([&] { encodeOperation(big); }), HasSubstr("over 1048576 bytes"));
    const std::string huge(kMaxMessageBytes + 1, '\0');
    EXPECT_THAT(errorOf([&] { decodeOperation(huge); }), HasSubstr("at most 1048576"));

    // A length field claiming 4 GiB fails on the bound, before any allocation.
    std::string lying = encodeOperation(sampleOperations()[0]);
    for (int i = 0; i < 4; ++i) lying[4 + i] = static_cast<char>(0xFF);
    EXPECT_THAT(errorOf([&] { decodeOperation(lying); }), HasSubstr("truncated"));

    Operation manyExpected{OpKind::UpdateAttribute, "/G/@a", false, {}, "1", {}};
    manyExpected.expected.assign(kMaxListItems + 1, "v");
    EXPECT_THROW(encodeOperation(manyExpected), Error);
    std::string countLie = encodeOperation(sampleOperations()[0]);
    for (int i = 0; i < 4; ++i) countLie[countLie.size() - 4 + i] = static_cast<char>(0x7F);
    EXPECT_THAT(errorOf([&] { decodeOperation(countLie); }), HasSubstr("at most 4096"));
}

TEST(Wire, RandomBytesNeverCrash) {
    std::mt19937 rng(1234);
    const std::string good = encodeBatch(sampleOperations());
    int rejected = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        std::string bytes = good;
        for (int flips = 0; flips < 3; ++flips) {
            bytes[rng() % bytes.size()] = static_cast<char>(rng());
        }
        try {
            (void)decodeBatch(bytes);
        } catch (const Error&) {
            ++rejected;
        }
    }
    EXPECT_GT(rejected, 0);
}

}  // namespace
}  // namespace marq::net
