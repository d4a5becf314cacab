// The thesis' Tables 6.1 and 6.2 as data.

#include "marq/chart/vocabulary.h"

#include <algorithm>

namespace marq::chart {

const std::vector<Word>& vocabulary() {
    using K = Word::Kind;
    static const std::vector<Word> kWords = {
        {"CLIENT_ShowDialog",
         K::Command,
         {"dialog", "audio"},
         false,
         "opens a dialog and optionally starts playing an audio file"},
        {"CLIENT_StartAudio", K::Command, {"audio"}, false, "starts playing an audio file"},
        {"CLIENT_StartModule", K::Command, {"module"}, false, "loads and starts an AR applet"},
        {"CLIENT_StopModule", K::Command, {"module"}, false, "stops and unloads an applet"},
        {"CLIENT_ModuleCommand",
         K::Command,
         {"command", "params"},
         false,
         "sends a command and optional parameters to an applet"},
        {"CLIENT_StartTimer",
         K::Command,
         {"timer", "duration"},
         false,
         "creates a named timer with a time-out in seconds"},
        {"CLIENT_ActivatePhotoMode", K::Command, {}, false, "activates the photo mode"},
        {"CLIENT_DeactivatePhotoMode", K::Command, {}, false, "deactivates the photo mode"},
        {"CLIENT_ShowActionAR",
         K::Command,
         {"action"},
         false,
         "runs a scripted AR action (animation)"},
        {"CLIENT_ActivateTools",
         K::Command,
         {"tools"},
         true,
         "activates one or more tools in the inventory"},
        {"CLIENT_DeactivateTools",
         K::Command,
         {"tools"},
         true,
         "deactivates one or more tools in the inventory"},
        {"CLIENT_LeaveContext",
         K::Command,
         {"context"},
         false,
         "tells the device to leave the context (hotspot)"},
        {"DB_InventoryStore", K::Command, {"item"}, false, "puts an item into the inventory"},
        {"DB_CloseContext", K::Command, {"context"}, false, "closes a context (hotspot)"},
        {"DB_ValueSet",
         K::Command,
         {"name", "value"},
         false,
         "sets a game value (inter-hotspot communication)"},
        {"CLIENT_Action", K::Guard, {"action"}, false, "the device sent the action ACTION"},
        {"CLIENT_AudioFinished",
         K::Guard,
         {"audio"},
         false,
         "the device finished playing an audio file"},
        {"CLIENT_TimerFinished", K::Guard, {"timer"}, false, "a named timer ran out"},
        {"DB_InventoryFull", K::Guard, {}, false, "the inventory is full"},
        {"DB_InventoryNotFull", K::Guard, {}, false, "the inventory is not full"},
        {"DB_InventoryIs", K::Guard, {"item"}, false, "the inventory holds the item"},
        {"DB_MarkerVisible",
         K::Guard,
         {"marker"},
         false,
         "the marker is visible to the registered device"},
        {"DB_MarkerNotVisible",
         K::Guard,
         {"marker"},
         false,
         "the marker is not visible to the registered device"},
        {"DB_ValueIs", K::Guard, {"name", "value"}, false, "a game value has this value"},
        {"DB_PlayerRegistered", K::Guard, {}, false, "a player is registered at the context"},
    };
    return kWords;
}

const Word* findWord(std::string_view name) {
    const auto& words = vocabulary();
    const auto it =
        std::find_if(words.begin(), words.end(), [&](const Word& w) { return w.name == name; });
    return it == words.end() ? nullptr : &*it;
}

Json DataModelHost::call(const Word& word, const Json&, const SourceLocation& where) {
    throw ExecutionError(where.text() + ": " + word.name + " has no vocabulary here");
}

bool isVocabularyName(std::string_view name) {
    return name.rfind("CLIENT_", 0) == 0 || name.rfind("DB_", 0) == 0;
}

Json namedArguments(const Word& word, const Json& positional, const SourceLocation& where) {
    Json named = Json::object();
    if (!positional.is_array()) return named;
    const std::size_t n = positional.size();
    for (std::size_t i = 0; i < word.params.size() && i < n; ++i) {
        const bool rest = word.variadic && i + 1 == word.params.size();
        if (rest) {
            named[word.params[i]] =
                Json(positional.begin() + static_cast<std::ptrdiff_t>(i), positional.end());
            return named;
        }
        if (!positional[i].is_null()) named[word.params[i]] = positional[i];
    }
    if (n > word.params.size())
        throw ExecutionError(where.text() + ": " + word.name + " takes " +
                             std::to_string(word.params.size()) + " argument(s), not " +
                             std::to_string(n));
    return named;
}

}  // namespace marq::chart
