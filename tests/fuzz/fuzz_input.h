#pragma once
/// \file
/// What every fuzz target shares: the parsers read files by path, so an input
/// is written to a file in a directory of this process (on /dev/shm when it
/// exists: 100,000s of inputs must not touch a disk), reused for each input.
/// Inputs the parsers refuse throw marq::Error, which is their contract;
/// anything else escaping (another exception, a sanitizer report) is a find.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace marq::fuzz {

inline std::filesystem::path scratchPath() {
    std::filesystem::path base = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp";
    return base / ("marq-fuzz-" + std::to_string(::getpid()));
}

/// This process' scratch directory, made at the first call and removed when
/// the process exits (libFuzzer ends with exit(), also after a find).
inline const std::filesystem::path& scratchDirectory() {
    static const std::filesystem::path directory = [] {
        std::filesystem::path dir = scratchPath();
        std::filesystem::create_directories(dir);
        std::atexit([] {
            std::error_code ignored;
            std::filesystem::remove_all(scratchPath(), ignored);
        });
        return dir;
    }();
    return directory;
}

/// Writes `bytes` to `name` in the scratch directory and returns its path.
inline std::filesystem::path writeFile(std::string_view name, std::string_view bytes) {
    std::filesystem::path file = scratchDirectory() / name;
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return file;
}

inline std::string_view asText(const std::uint8_t* data, std::size_t size) {
    return {reinterpret_cast<const char*>(data), size};
}

/// Splits an input at its first "\n--\n" line: two files from one input
/// (a recording's index and its data, a scene and its glTF). No separator:
/// all of it is the first part.
inline std::pair<std::string_view, std::string_view> splitInput(std::string_view input) {
    constexpr std::string_view separator = "\n--\n";
    std::size_t at = input.find(separator);
    if (at == std::string_view::npos) return {input, {}};
    return {input.substr(0, at), input.substr(at + separator.size())};
}

/// Reads the first and the last byte of a frame's first plane, where a
/// source that believed a bad header would point outside its file.
template <typename Frame>
inline void touchFrame(const Frame& frame) {
    const auto& plane = frame.planes[0];
    if (plane.data == nullptr || frame.height <= 0 || plane.stride <= 0) return;
    std::size_t last =
        static_cast<std::size_t>(plane.stride) * static_cast<std::size_t>(frame.height) - 1;
    volatile std::uint8_t sink = plane.data[0];
    sink = plane.data[last];
    (void)sink;
}

}  // namespace marq::fuzz
