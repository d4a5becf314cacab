#pragma once
/// \file
/// A scratch directory owned by the calling test process.
///
/// CTest runs every discovered test as its own process, several at once, so a
/// fixed name under /tmp is shared between tests that run side by side: one
/// test truncates a file another is reading. Each process gets its own
/// directory instead, made at the first call and removed when it exits.

#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace marq::testing {

/// This process' scratch directory. Not thread-safe on the first call; tests
/// call it from their main thread.
inline const std::filesystem::path& scratchDirectory() {
    struct Owned {
        std::filesystem::path path;
        Owned() {
            std::string pattern =
                (std::filesystem::temp_directory_path() / "marq-test-XXXXXX").string();
            if (::mkdtemp(pattern.data()) == nullptr) {
                throw std::runtime_error("mkdtemp failed for " + pattern);
            }
            path = pattern;
        }
        ~Owned() {
            std::error_code ignored;
            std::filesystem::remove_all(path, ignored);
        }
        Owned(const Owned&) = delete;
        Owned& operator=(const Owned&) = delete;
    };
    static const Owned owned;
    return owned.path;
}

}  // namespace marq::testing
