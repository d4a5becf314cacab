#include "marq/base/marker_family.h"

#include <string>

#include "marq/base/error.h"

namespace marq {

std::string_view familyName(MarkerFamily family) {
    switch (family) {
        case MarkerFamily::Tag36h11: return "tag36h11";
        case MarkerFamily::Tag36h10: return "tag36h10";
        case MarkerFamily::Tag25h9: return "tag25h9";
        case MarkerFamily::Tag16h5: return "tag16h5";
        case MarkerFamily::ArtkSimple: return "artk-simple";
        case MarkerFamily::ArtkSimpleThin: return "artk-simple-thin";
        case MarkerFamily::ArtkBch: return "artk-bch";
        case MarkerFamily::Template: return "template";
    }
    return "unknown";
}

MarkerFamily parseFamily(std::string_view name) {
    for (MarkerFamily family :
         {MarkerFamily::Tag36h11, MarkerFamily::Tag36h10, MarkerFamily::Tag25h9,
          MarkerFamily::Tag16h5, MarkerFamily::ArtkSimple, MarkerFamily::ArtkSimpleThin,
          MarkerFamily::ArtkBch, MarkerFamily::Template}) {
        if (name == familyName(family)) return family;
    }
    throw Error(
        "unknown marker family '" + std::string(name) +
        "' (known: tag36h11, tag36h10, tag25h9, tag16h5, artk-simple, artk-simple-thin, artk-bch, "
        "template)");
}

}  // namespace marq
