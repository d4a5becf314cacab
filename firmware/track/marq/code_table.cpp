#include "code_table.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>

#include <algorithm>
#include <memory>
#include <numeric>

#include "marq/base/error.h"

namespace marq::track {
namespace {

struct FamilyFunctions {
    apriltag_family_t* (*create)();
    void (*destroy)(apriltag_family_t*);
};

/// ARToolKitPlus simple id: the 9 id bits four times (offsets 0, 9, 18, 27)
/// under a fixed mask, so a single bad cell is still read unambiguously.
std::uint64_t artkSimpleCode(std::uint64_t id) {
    constexpr std::uint64_t kMask = 0x6dc269c27ULL;
    return (id | id << 9 | id << 18 | id << 27) ^ kMask;
}

/// ARToolKitPlus BCH id: the (36, 12, 9) binary BCH code (GF(2^6), x^6 + x
/// + 1, shortened from 63), systematic: parity in bits 0..23, the id in bits
/// 24..35, then a fixed mask so id 0 is not all black.
std::uint64_t artkBchCode(std::uint64_t id) {
    constexpr std::uint64_t kGenerator = 0x1DB2777ULL;  // degree 24
    constexpr std::uint64_t kMask = 0x8F80B8750ULL;
    const std::uint64_t shifted = id << 24;
    std::uint64_t remainder = shifted;
    for (int bit = 35; bit >= 24; --bit) {
        if ((remainder >> bit) & 1U) remainder ^= kGenerator << (bit - 24);
    }
    return (shifted | remainder) ^ kMask;
}

FamilyFunctions functionsOf(MarkerFamily family) {
    switch (family) {
        case MarkerFamily::Tag36h11: return {tag36h11_create, tag36h11_destroy};
        case MarkerFamily::Tag36h10: return {tag36h10_create, tag36h10_destroy};
        case MarkerFamily::Tag25h9: return {tag25h9_create, tag25h9_destroy};
        case MarkerFamily::Tag16h5: return {tag16h5_create, tag16h5_destroy};
        default: break;
    }
    throw Error("marker family " + std::string(familyName(family)) + " has no AprilTag table");
}

void addRotationsAndIndex(CodeTable& table);

CodeTable artkCodeTable(MarkerFamily family) {
    CodeTable table;
    table.family = family;
    // 6 x 6 data cells inside a border of 3 cells (standard, 1/4 of the
    // width) or 1 cell (thin, 1/8); bit 35 is the top-left cell.
    const int border = family == MarkerFamily::ArtkSimple ? 3 : 1;
    table.widthAtBorder = 6 + 2 * border;
    table.minHamming = family == MarkerFamily::ArtkBch ? 9 : 4;
    for (int n = 0; n < 36; ++n) {
        table.bitX.push_back(static_cast<std::int16_t>(border + n % 6));
        table.bitY.push_back(static_cast<std::int16_t>(border + n / 6));
    }
    const int count = family == MarkerFamily::ArtkBch ? 4096 : 512;
    for (int id = 0; id < count; ++id) {
        table.codes.push_back(family == MarkerFamily::ArtkBch
                                  ? artkBchCode(static_cast<std::uint64_t>(id))
                                  : artkSimpleCode(static_cast<std::uint64_t>(id)));
    }
    addRotationsAndIndex(table);
    return table;
}

CodeTable apriltagCodeTable(MarkerFamily family) {
    const FamilyFunctions functions = functionsOf(family);
    const std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)> source(
        functions.create(), functions.destroy);
    if (!source) throw Error("libapriltag cannot create family " + std::string(familyName(family)));
    CodeTable table;
    table.family = family;
    table.widthAtBorder = source->width_at_border;
    table.reversedBorder = source->reversed_border;
    table.minHamming = static_cast<int>(source->h);
    const auto bits = static_cast<int>(source->nbits);
    if (bits > 64) throw Error(std::string(familyName(family)) + " has more than 64 bits");
    for (int i = 0; i < bits; ++i) {
        // libapriltag stores cells outside the border as negative ints in
        // its unsigned arrays.
        table.bitX.push_back(
            static_cast<std::int16_t>(static_cast<std::int32_t>(source->bit_x[i])));
        table.bitY.push_back(
            static_cast<std::int16_t>(static_cast<std::int32_t>(source->bit_y[i])));
    }
    table.codes.assign(source->codes, source->codes + source->ncodes);
    addRotationsAndIndex(table);
    return table;
}

void addRotationsAndIndex(CodeTable& table) {
    const MarkerFamily family = table.family;
    const auto bits = static_cast<int>(table.bitX.size());
    // A quarter turn takes cell (x, y) to (w - 1 - y, x).
    const int w = table.widthAtBorder;
    for (int k = 0; k < 4; ++k) {
        for (int i = 0; i < bits; ++i) {
            int x = table.bitX[i], y = table.bitY[i];
            for (int turn = 0; turn < k; ++turn) {
                const int turned = w - 1 - y;
                y = x;
                x = turned;
            }
            int match = -1;
            for (int j = 0; j < bits; ++j) {
                if (table.bitX[j] == x && table.bitY[j] == y) match = j;
            }
            if (match < 0) {
                throw Error(std::string(familyName(family)) +
                            ": bit layout is not symmetric under a quarter turn");
            }
            table.rotatedBit[k].push_back(static_cast<std::uint8_t>(match));
        }
    }

    std::vector<std::int32_t> order(table.codes.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](std::int32_t a, std::int32_t b) { return table.codes[a] < table.codes[b]; });
    for (std::int32_t id : order) {
        table.sortedCodes.push_back(table.codes[id]);
        table.sortedIds.push_back(id);
    }
}

}  // namespace

CodeTable codeTableFor(MarkerFamily family) {
    switch (family) {
        case MarkerFamily::ArtkSimple:
        case MarkerFamily::ArtkSimpleThin:
        case MarkerFamily::ArtkBch: return artkCodeTable(family);
        default: return apriltagCodeTable(family);
    }
}

}  // namespace marq::track
