// What a client asks of the shared state (net/state_document.cpp,
// net/script.cpp): the first byte picks the kind, the rest is its text —
//   0: an XPath, run by every XPath operation;
//   1: an XML fragment, added under /world and under every <room>;
//   2: a script (docs/marq-stated.md), compiled and run;
//   3: a wire-encoded batch (wire.h), decoded and applied operation by operation.
#include <vector>

#include "fuzz_input.h"
#include "marq/base/error.h"
#include "marq/net/script.h"
#include "marq/net/state_document.h"
#include "marq/net/wire.h"

namespace {

using marq::net::Operation;
using marq::net::StateDocument;

constexpr std::string_view kWorld =
    R"(<world><room id="a" lights="on"><door open="false"/></room><room id="b"/>)"
    R"(<players count="2"><player name="x" score="1"/></players></world>)";

void runXPath(StateDocument& doc, std::string_view xpath) {
    (void)doc.getElement(xpath);
    (void)doc.getElementExists(xpath);
    (void)doc.getAttribute(xpath, true);
    (void)doc.updateAttribute(xpath, "1");
    (void)doc.addAttribute(xpath, "fuzz", "1");
    (void)doc.removeAttribute(xpath);
    (void)doc.addElement(xpath, "<x/>", true);
    (void)doc.removeElement(xpath);
}

void addFragment(StateDocument& doc, std::string_view xml) {
    (void)doc.addElements("/world", xml);
    (void)doc.addElement("//room", xml);
    (void)doc.getElement("/world");
}

void runScript(StateDocument& doc, std::string_view xml) {
    marq::net::Script script;
    if (!marq::net::Script::compile(xml, script).ok()) return;
    std::vector<Operation> applied;
    (void)script.run(doc, applied);
}

void applyBatch(StateDocument& doc, std::string_view bytes) {
    std::vector<Operation> ops;
    try {
        ops = marq::net::decodeBatch(bytes);
    } catch (const marq::Error&) {
        return;
    }
    for (const Operation& op : ops) {
        if (op.kind == marq::net::OpKind::InvokeScript) continue;  // StateStore's
        (void)doc.apply(op);
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    static const StateDocument world = [] {
        StateDocument doc;
        if (!doc.load(kWorld).ok()) __builtin_trap();
        return doc;
    }();
    StateDocument doc = world;
    std::string_view text = marq::fuzz::asText(data + 1, size - 1);
    switch (data[0] % 4) {
        case 0: runXPath(doc, text); break;
        case 1: addFragment(doc, text); break;
        case 2: runScript(doc, text); break;
        default: applyBatch(doc, text); break;
    }
    (void)doc.toXml();
    return 0;
}
