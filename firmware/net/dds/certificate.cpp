// The device name a certificate proves: the common name of its subject
// (security_provisioning.h). A small bounds-checked DER walk instead of a
// link to libcrypto: the name is all marq reads from a certificate, and
// Cyclone's authentication plugin checks everything else (the chain to the
// venue CA, the validity, the key).

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>

#include "marq/base/error.h"
#include "marq/net/security_provisioning.h"

namespace marq::net {
namespace {

/// One DER element: its tag and contents, inside a parent's bytes.
struct Tlv {
    std::uint8_t tag = 0;
    std::string_view contents;
};

class DerReader {
public:
    DerReader(std::string_view bytes, const std::filesystem::path& file)
        : bytes_(bytes), file_(file) {}

    bool atEnd() const { return pos_ >= bytes_.size(); }

    Tlv next() {
        if (bytes_.size() - pos_ < 2) fail("truncated element");
        Tlv t;
        t.tag = static_cast<std::uint8_t>(bytes_[pos_++]);
        if ((t.tag & 0x1f) == 0x1f) fail("multi-byte tags are not used in certificates");
        std::size_t length = static_cast<std::uint8_t>(bytes_[pos_++]);
        if (length & 0x80) {
            // Long form: the low bits give how many length bytes follow;
            // four cover any certificate (a 4 GiB one is no certificate).
            const std::size_t count = length & 0x7f;
            if (count == 0 || count > 4 || bytes_.size() - pos_ < count) fail("bad length");
            length = 0;
            for (std::size_t i = 0; i < count; ++i)
                length = (length << 8) | static_cast<std::uint8_t>(bytes_[pos_++]);
        }
        if (bytes_.size() - pos_ < length) fail("element runs past its parent");
        t.contents = bytes_.substr(pos_, length);
        pos_ += length;
        return t;
    }

    Tlv expect(std::uint8_t tag, const char* what) {
        const Tlv t = next();
        if (t.tag != tag) fail(std::string("expected ") + what);
        return t;
    }

    [[noreturn]] void fail(const std::string& why) const {
        throw Error::inFile(file_, "not an X.509 certificate marq can read: " + why);
    }

private:
    std::string_view bytes_;
    const std::filesystem::path& file_;
    std::size_t pos_ = 0;
};

constexpr std::uint8_t kSequence = 0x30, kSet = 0x31, kInteger = 0x02, kOid = 0x06;
constexpr std::uint8_t kExplicitVersion = 0xa0;
/// id-at-commonName, 2.5.4.3.
constexpr std::string_view kCommonNameOid = "\x55\x04\x03";

std::string base64Decode(std::string_view text, const std::filesystem::path& file) {
    std::string out;
    std::uint32_t buffer = 0;
    int bits = 0;
    for (const char c : text) {
        int v = -1;
        if (c >= 'A' && c <= 'Z') v = c - 'A';
        if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
        if (c >= '0' && c <= '9') v = c - '0' + 52;
        if (c == '+') v = 62;
        if (c == '/') v = 63;
        if (c == '=' || c == '\n' || c == '\r' || c == ' ') continue;
        if (v < 0) throw Error::inFile(file, "the PEM block holds a character that is not base64");
        buffer = (buffer << 6) | static_cast<std::uint32_t>(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out += static_cast<char>((buffer >> bits) & 0xff);
        }
    }
    return out;
}

/// The DER of the first "CERTIFICATE" PEM block of `file`.
std::string readPemCertificate(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw Error::inFile(file, "cannot open the certificate");
    std::stringstream s;
    s << in.rdbuf();
    const std::string text = s.str();
    constexpr std::string_view kBegin = "-----BEGIN CERTIFICATE-----",
                               kEnd = "-----END CERTIFICATE-----";
    const auto begin = text.find(kBegin);
    const auto end = begin == std::string::npos ? begin : text.find(kEnd, begin);
    if (end == std::string::npos)
        throw Error::inFile(file, "no '-----BEGIN CERTIFICATE-----' block (a PEM certificate)");
    return base64Decode(
        std::string_view(text).substr(begin + kBegin.size(), end - begin - kBegin.size()), file);
}

}  // namespace

std::string certificateDevice(const std::filesystem::path& pemFile) {
    const std::string der = readPemCertificate(pemFile);
    DerReader certificate(der, pemFile);
    DerReader outer(certificate.expect(kSequence, "the certificate SEQUENCE").contents, pemFile);
    DerReader tbs(outer.expect(kSequence, "tbsCertificate").contents, pemFile);
    Tlv field = tbs.next();
    if (field.tag == kExplicitVersion) field = tbs.next();
    if (field.tag != kInteger) tbs.fail("expected the serial number");
    tbs.expect(kSequence, "the signature algorithm");
    tbs.expect(kSequence, "the issuer");
    tbs.expect(kSequence, "the validity");
    DerReader subject(tbs.expect(kSequence, "the subject").contents, pemFile);
    std::string name;
    int names = 0;
    while (!subject.atEnd()) {
        DerReader rdn(subject.expect(kSet, "a relative distinguished name").contents, pemFile);
        while (!rdn.atEnd()) {
            DerReader attribute(rdn.expect(kSequence, "an attribute").contents, pemFile);
            const Tlv type = attribute.expect(kOid, "an attribute type");
            const Tlv value = attribute.next();
            if (type.contents != kCommonNameOid) continue;
            name = std::string(value.contents);
            ++names;
        }
    }
    if (names != 1)
        throw Error::inFile(pemFile, "the certificate's subject has " + std::to_string(names) +
                                         " common names (CN); a device's has exactly one");
    if (!validDeviceName(name))
        throw Error::inFile(pemFile, "the certificate's subject CN '" + name.substr(0, 80) +
                                         "' is not a device name (1-64 letters, digits, '-', "
                                         "'_'): provision it with 'marq state provision'");
    return name;
}

bool validDeviceName(std::string_view name) {
    if (name.empty() || name.size() > 64) return false;
    for (const char c : name) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                        (c >= '0' && c <= '9') || c == '-' || c == '_';
        if (!ok) return false;
    }
    return true;
}

}  // namespace marq::net
