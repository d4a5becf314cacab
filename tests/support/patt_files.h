#pragma once
// Classic ARToolKit template patterns for tests: two pictures no turn or
// mirror of which looks like the other, written as .patt files the way
// ARToolKit's mk_patt writes them.

#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace marq::testing {

constexpr int kPattSide = 16;
using PattPicture = std::array<std::array<int, kPattSide>, kPattSide>;

/// A letter F with a dot bottom right, dark 30 on light 220 as a camera
/// records them, with a light cell between the dark cells and the border
/// as printed ARToolKit patterns have.
inline PattPicture pattLetterF() {
    PattPicture p;
    for (int y = 0; y < kPattSide; ++y) {
        for (int x = 0; x < kPattSide; ++x) {
            const bool stem = x >= 2 && x < 6 && y >= 2 && y < 14;
            const bool top = x >= 6 && x < 14 && y >= 2 && y < 6;
            const bool middle = x >= 6 && x < 11 && y >= 8 && y < 11;
            const bool dot = x >= 11 && x < 14 && y >= 11 && y < 14;
            p[y][x] = stem || top || middle || dot ? 30 : 220;
        }
    }
    return p;
}

/// A triangle with a notch.
inline PattPicture pattTriangle() {
    PattPicture p;
    for (int y = 0; y < kPattSide; ++y) {
        for (int x = 0; x < kPattSide; ++x) {
            const bool notch = y >= 9 && y < 13 && x >= 3 && x < 6;
            const bool margin = x == 0 || y == kPattSide - 1;
            p[y][x] = x <= y && !notch && !margin ? 30 : 220;
        }
    }
    return p;
}

/// .patt text: rotation k is the picture turned k quarter turns
/// counter-clockwise, three colour planes each.
inline std::string pattText(const PattPicture& picture) {
    std::ostringstream text;
    PattPicture turned = picture;
    for (int k = 0; k < 4; ++k) {
        for (int plane = 0; plane < 3; ++plane) {
            for (int y = 0; y < kPattSide; ++y) {
                for (int x = 0; x < kPattSide; ++x) text << (x ? " " : "") << turned[y][x];
                text << '\n';
            }
        }
        text << '\n';
        PattPicture next;
        for (int y = 0; y < kPattSide; ++y)
            for (int x = 0; x < kPattSide; ++x) next[y][x] = turned[x][kPattSide - 1 - y];
        turned = next;
    }
    return text.str();
}

/// A fresh directory under the test's temporary directory, removed at the
/// end, holding f.patt and triangle.patt.
struct PattDirectory {
    std::filesystem::path dir;
    std::filesystem::path letterF, triangle;

    explicit PattDirectory(const std::string& name)
        : dir(std::filesystem::path(::testing::TempDir()) /
              (name + "_" + std::to_string(::getpid()))) {
        std::filesystem::remove_all(dir);
        std::filesystem::create_directories(dir);
        letterF = dir / "f.patt";
        triangle = dir / "triangle.patt";
        std::ofstream(letterF) << pattText(pattLetterF());
        std::ofstream(triangle) << pattText(pattTriangle());
    }
    ~PattDirectory() { std::filesystem::remove_all(dir); }
    PattDirectory(const PattDirectory&) = delete;
    PattDirectory& operator=(const PattDirectory&) = delete;

    std::filesystem::path write(const std::string& name, const std::string& text) const {
        const std::filesystem::path path = dir / name;
        std::ofstream(path) << text;
        return path;
    }
};

}  // namespace marq::testing
