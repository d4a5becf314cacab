#include "marq/net/wire.h"

#include <algorithm>
#include <cstdint>

#include "marq/base/error.h"

namespace marq::net {
namespace {

constexpr std::uint8_t kVersion = 1;
constexpr std::uint8_t kTagOperation = 'O';
constexpr std::uint8_t kTagBatch = 'B';
constexpr std::uint8_t kTagResult = 'R';
constexpr std::uint8_t kTagBatchResult = 'S';
constexpr std::uint8_t kTagRequest = 'T';
constexpr std::uint8_t kTagTimedRequest = 'U';
constexpr std::uint8_t kTagFlooredRequest = 'V';
constexpr std::uint8_t kTagScript = 'M';
constexpr std::uint8_t kFlagOnlyFirst = 1;

class Writer {
public:
    explicit Writer(std::uint8_t tag, WireLimits limits = kNetworkLimits) : limits_(limits) {
        u8(tag);
        u8(kVersion);
    }
    void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
    void u32(std::size_t v) {
        for (int shift = 0; shift < 32; shift += 8) u8(static_cast<std::uint8_t>(v >> shift));
    }
    void u64(std::uint64_t v) {
        for (int shift = 0; shift < 64; shift += 8) u8(static_cast<std::uint8_t>(v >> shift));
    }
    void result(const Result& r) {
        u8(static_cast<std::uint8_t>(r.status));
        u32(r.affected);
        str(r.message);
        list(r.values);
    }
    void str(std::string_view s) {
        check(s.size());
        u32(s.size());
        out_.append(s);
        check(0);
    }
    void list(const std::vector<std::string>& items) {
        if (items.size() > limits_.items) {
            throw Error("cannot encode a list of " + std::to_string(items.size()) +
                        " strings, at most " + std::to_string(limits_.items));
        }
        u32(items.size());
        for (const auto& s : items) str(s);
    }
    void operation(const Operation& op) {
        u8(static_cast<std::uint8_t>(op.kind));
        u8(op.onlyFirst ? kFlagOnlyFirst : 0);
        str(op.xpath);
        str(op.name);
        str(op.value);
        list(op.expected);
    }
    std::string take() { return std::move(out_); }

private:
    void check(std::size_t adding) const {
        if (out_.size() + adding > limits_.bytes) {
            throw Error("cannot encode a message over " + std::to_string(limits_.bytes) + " bytes");
        }
    }
    WireLimits limits_;
    std::string out_;
};

class Reader {
public:
    Reader(std::string_view bytes, std::uint8_t tag, const char* what,
           WireLimits limits = kNetworkLimits)
        : bytes_(bytes), what_(what), limits_(limits) {
        if (bytes.size() > limits_.bytes) {
            fail("is " + std::to_string(bytes.size()) + " bytes, at most " +
                 std::to_string(limits_.bytes) + " are accepted");
        }
        const std::uint8_t gotTag = u8();
        if (gotTag != tag) fail("expected tag '" + std::string(1, static_cast<char>(tag)) + "'");
        if (u8() != kVersion) fail("unsupported version, expected 1");
    }
    std::uint8_t u8() {
        need(1, "a byte");
        return static_cast<std::uint8_t>(bytes_[pos_++]);
    }
    std::uint32_t u32() {
        need(4, "a 32-bit number");
        std::uint32_t v = 0;
        for (int i = 0; i < 4; ++i) {
            v |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes_[pos_++])) << (8 * i);
        }
        return v;
    }
    std::uint64_t u64() {
        const std::uint64_t low = u32();
        return low | (static_cast<std::uint64_t>(u32()) << 32);
    }
    std::size_t position() const { return pos_; }
    Result result() {
        Result r;
        const std::uint8_t status = u8();
        if (status >= kStatusCount) fail("unknown status " + std::to_string(status));
        r.status = static_cast<Status>(status);
        r.affected = u32();
        r.message = str();
        r.values = list();
        return r;
    }
    std::string str() {
        const std::uint32_t size = u32();
        need(size, "a string of " + std::to_string(size) + " bytes");
        std::string s(bytes_.substr(pos_, size));
        pos_ += size;
        return s;
    }
    std::uint32_t count() {
        const std::size_t at = pos_;
        const std::uint32_t n = u32();
        if (n > limits_.items) {
            pos_ = at;
            fail("list of " + std::to_string(n) + " items, at most " +
                 std::to_string(limits_.items));
        }
        return n;
    }
    /// What to reserve for `n` items of at least `minBytes` each: never more
    /// than the bytes left could hold, whatever a count field claims.
    std::size_t plausible(std::uint32_t n, std::size_t minBytes) const {
        return std::min<std::size_t>(n, (bytes_.size() - pos_) / minBytes);
    }
    std::vector<std::string> list() {
        const std::uint32_t n = count();
        std::vector<std::string> items;
        items.reserve(plausible(n, 4));
        for (std::uint32_t i = 0; i < n; ++i) items.push_back(str());
        return items;
    }
    Operation operation() {
        Operation op;
        const std::size_t at = pos_;
        const std::uint8_t kind = u8();
        if (kind >= kOpKindCount) {
            pos_ = at;
            fail("unknown operation kind " + std::to_string(kind));
        }
        op.kind = static_cast<OpKind>(kind);
        const std::uint8_t flags = u8();
        if ((flags & ~kFlagOnlyFirst) != 0) {
            pos_ = at + 1;
            fail("unknown flags " + std::to_string(flags));
        }
        op.onlyFirst = (flags & kFlagOnlyFirst) != 0;
        op.xpath = str();
        op.name = str();
        op.value = str();
        op.expected = list();
        return op;
    }
    void end() {
        if (pos_ != bytes_.size()) {
            fail(std::to_string(bytes_.size() - pos_) + " trailing bytes after the message");
        }
    }
    [[noreturn]] void fail(const std::string& message) const {
        throw Error(std::string(what_) + ": byte " + std::to_string(pos_) + ": " + message);
    }

private:
    void need(std::size_t n, const std::string& what) const {
        if (bytes_.size() - pos_ < n) {
            fail("truncated: expected " + what + ", " + std::to_string(bytes_.size() - pos_) +
                 " bytes left");
        }
    }
    std::string_view bytes_;
    const char* what_;
    WireLimits limits_;
    std::size_t pos_ = 0;
};

}  // namespace

std::string encodeOperation(const Operation& op) {
    Writer w(kTagOperation);
    w.operation(op);
    return w.take();
}

std::string encodeBatch(std::span<const Operation> ops, WireLimits limits) {
    if (ops.size() > limits.items) {
        throw Error("cannot encode a batch of " + std::to_string(ops.size()) +
                    " operations, at most " + std::to_string(limits.items));
    }
    Writer w(kTagBatch, limits);
    w.u32(ops.size());
    for (const auto& op : ops) w.operation(op);
    return w.take();
}

std::string encodeResult(const Result& result) {
    Writer w(kTagResult);
    w.result(result);
    return w.take();
}

std::string encodeBatchResult(const BatchResult& batch) {
    if (batch.results.size() > kMaxListItems) {
        throw Error("cannot encode the results of " + std::to_string(batch.results.size()) +
                    " operations, at most " + std::to_string(kMaxListItems));
    }
    Writer w(kTagBatchResult);
    w.u8(static_cast<std::uint8_t>(batch.status));
    w.u32(batch.failedIndex);
    w.u32(batch.results.size());
    for (const Result& r : batch.results) w.result(r);
    return w.take();
}

BatchResult decodeBatchResult(std::string_view bytes) {
    Reader r(bytes, kTagBatchResult, "batch result message");
    BatchResult batch;
    const std::uint8_t status = r.u8();
    if (status >= kStatusCount) r.fail("unknown status " + std::to_string(status));
    batch.status = static_cast<Status>(status);
    batch.failedIndex = r.u32();
    const std::uint32_t n = r.count();
    batch.results.reserve(r.plausible(n, 13));  // the smallest encoded result
    for (std::uint32_t i = 0; i < n; ++i) batch.results.push_back(r.result());
    r.end();
    return batch;
}

std::string encodeRequestTag(const RequestTag& tag) {
    Writer w(kTagFlooredRequest);
    w.str(tag.session);
    w.u64(tag.request);
    w.u64(static_cast<std::uint64_t>(tag.unixMs));
    w.u64(tag.answeredBelow);
    return w.take();
}

std::size_t decodeRequestTag(std::string_view bytes, RequestTag& tag) {
    if (bytes.empty()) return 0;
    const auto kind = static_cast<std::uint8_t>(bytes[0]);
    if (kind != kTagRequest && kind != kTagTimedRequest && kind != kTagFlooredRequest) return 0;
    Reader r(bytes, kind, "request tag", kJournalLimits);
    tag.session = r.str();
    tag.request = r.u64();
    tag.unixMs = kind == kTagRequest ? 0 : static_cast<std::int64_t>(r.u64());
    // Older journals kept only the highest request id of a session, taking
    // every id below it for applied: read them the same way.
    tag.answeredBelow = kind == kTagFlooredRequest ? r.u64() : tag.request;
    return r.position();
}

std::string encodeScriptRegistration(std::string_view xml) {
    Writer w(kTagScript, kJournalLimits);
    w.str(xml);
    return w.take();
}

bool decodeScriptRegistration(std::string_view bytes, std::string& xml) {
    if (bytes.empty() || static_cast<std::uint8_t>(bytes[0]) != kTagScript) return false;
    Reader r(bytes, kTagScript, "script registration", kJournalLimits);
    xml = r.str();
    r.end();
    return true;
}

Operation decodeOperation(std::string_view bytes) {
    Reader r(bytes, kTagOperation, "operation message");
    Operation op = r.operation();
    r.end();
    return op;
}

std::vector<Operation> decodeBatch(std::string_view bytes, WireLimits limits) {
    Reader r(bytes, kTagBatch, "batch message", limits);
    const std::uint32_t n = r.count();
    std::vector<Operation> ops;
    ops.reserve(r.plausible(n, 18));  // the smallest encoded operation
    for (std::uint32_t i = 0; i < n; ++i) ops.push_back(r.operation());
    r.end();
    return ops;
}

Result decodeResult(std::string_view bytes) {
    Reader r(bytes, kTagResult, "result message");
    Result result = r.result();
    r.end();
    return result;
}

}  // namespace marq::net
