// The graphics room's XML attribute reader (firmware/gfx/xml/reader.h), which
// scene files and UI files share: every failure is "FILE:LINE: reason" at
// the element, and values are read against what the element allows.
#include <gtest/gtest.h>

#include <array>
#include <string>
#include <string_view>

#include "marq/base/error.h"
#include "xml/reader.h"
#include "xml/scalar.h"

namespace marq::gfx::xml {
namespace {

constexpr std::string_view kText =
    "<Root>\n"
    "  <A n=\"7\" big=\"99\" f=\"0.25\" nan=\"nan\" c6=\"#102030\" c8=\"#10203080\"/>\n"
    "  <B bad=\"7x\" word=\"middle\" c=\"red\"/>\n"
    "</Root>\n";

/// The message of what `f` throws; empty when it throws nothing.
template <typename F>
std::string failure(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return {};
}

TEST(XmlReader, MalformedTextFailsAtItsLine) {
    const std::string message = failure([] { Reader("<Root>\n<A>\n</Root>\n", "bad.xml"); });
    EXPECT_EQ(message.rfind("bad.xml:3: not well-formed XML", 0), 0U) << message;
}

TEST(XmlReader, ElementsKnowTheirLine) {
    const Reader xml(kText, "f.xml");
    EXPECT_EQ(xml.lineOf(xml.root()), 1);
    EXPECT_EQ(xml.lineOf(xml.root().child("A")), 2);
    EXPECT_EQ(xml.lineOf(xml.root().child("B")), 3);
    EXPECT_EQ(failure([&] { xml.fail(xml.root().child("B"), "why"); }), "f.xml:3: why");
}

TEST(XmlReader, UnknownAttributesNameTheKnownOnes) {
    const Reader xml(kText, "f.xml");
    static constexpr std::array<std::string_view, 3> kB = {"bad", "word", "c"};
    EXPECT_EQ(failure([&] { xml.checkAttributes(xml.root().child("B"), kB); }), "");
    static constexpr std::array<std::string_view, 2> kFew = {"bad", "c"};
    EXPECT_EQ(failure([&] { xml.checkAttributes(xml.root().child("B"), kFew); }),
              "f.xml:3: <B> has no attribute \"word\" (known: bad, c)");
}

TEST(XmlReader, IntegersAndNumbersAreCheckedAgainstTheirRange) {
    const Reader xml(kText, "f.xml");
    const pugi::xml_node a = xml.root().child("A");
    const pugi::xml_node b = xml.root().child("B");
    EXPECT_EQ(xml.integer(a, "n", 0, 0, 10), 7);
    EXPECT_EQ(xml.integer(a, "absent", 3, 0, 10), 3);
    EXPECT_EQ(failure([&] { xml.integer(a, "big", 0, 0, 10); }),
              "f.xml:2: big=\"99\": expected an integer 0..10");
    EXPECT_EQ(failure([&] { xml.integer(b, "bad", 0, 0, 10); }),
              "f.xml:3: bad=\"7x\": expected an integer 0..10");
    EXPECT_EQ(failure([&] { xml.integer(a, "absent", 0, 0, 10, true); }),
              "f.xml:2: <A> needs absent=\"...\"");
    EXPECT_DOUBLE_EQ(xml.number(a, "f", 1, 0, 1), 0.25);
    EXPECT_DOUBLE_EQ(xml.number(a, "absent", 0.5, 0, 1), 0.5);
    EXPECT_NE(
        failure([&] { xml.number(a, "nan", 0, 0, 1); }).find("nan=\"nan\": expected a number"),
        std::string::npos);
}

TEST(XmlReader, ColoursAreOpaqueOrAlphaLast) {
    const Reader xml(kText, "f.xml");
    const pugi::xml_node a = xml.root().child("A");
    EXPECT_EQ(xml.color(a, "c6", 0), 0xFF102030U);
    EXPECT_EQ(xml.color(a, "c8", 0), 0x80102030U);  // #rrggbbaa: alpha last
    EXPECT_EQ(xml.color(a, "absent", 0x12345678U), 0x12345678U);
    EXPECT_EQ(failure([&] { xml.color(xml.root().child("B"), "c", 0); }),
              "f.xml:3: c=\"red\": expected a colour #rrggbb or #rrggbbaa");
}

TEST(XmlReader, ChoicesListTheAllowedNames) {
    const Reader xml(kText, "f.xml");
    static constexpr std::pair<std::string_view, int> kWords[] = {
        {"left", 1}, {"center", 2}, {"right", 3}};
    EXPECT_EQ(xml.choice(xml.root().child("A"), "word", 9, kWords), 9);
    EXPECT_EQ(failure([&] { xml.choice(xml.root().child("B"), "word", 9, kWords); }),
              "f.xml:3: word=\"middle\": expected left, center or right");
}

TEST(XmlScalar, TheWholeTextIsTheNumber) {
    EXPECT_EQ(parseScalar<int>("42"), 42);
    EXPECT_EQ(parseScalar<int>("-3"), -3);
    EXPECT_FALSE(parseScalar<int>(""));
    EXPECT_FALSE(parseScalar<int>("4 "));
    EXPECT_FALSE(parseScalar<int>("+4"));  // from_chars takes no '+'
    EXPECT_FALSE(parseScalar<int>("1.5"));
    EXPECT_EQ(parseScalar<float>("1.5"), 1.5F);
    EXPECT_FALSE(parseScalar<double>("1.5e"));
}

}  // namespace
}  // namespace marq::gfx::xml
