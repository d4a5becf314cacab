// The state store's files beside the journal (net/snapshot.cpp,
// net/state_store.cpp): the first byte picks which one the rest is —
// 0: state.snapshot ("MARQSNP1" seq length crc xml), 1: state.sessions,
// 2: state.scripts — and a store is opened on it (recovery).
#include "fuzz_input.h"
#include "marq/base/error.h"
#include "marq/net/snapshot.h"
#include "marq/net/state_store.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    static constexpr const char* kFiles[] = {"state.snapshot", "state.sessions", "state.scripts"};
    std::filesystem::path directory = marq::fuzz::scratchDirectory() / "store";
    std::filesystem::remove_all(directory);
    std::filesystem::create_directories(directory);
    std::filesystem::path file = directory / kFiles[data[0] % 3];
    std::ofstream(file, std::ios::binary)
        .write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
    try {
        if (data[0] % 3 == 0) (void)marq::net::readSnapshot(file);
        marq::net::StoreOptions options;
        options.directory = directory;
        options.sync = false;  // tmpfs: nothing to sync
        options.clock = [] { return std::int64_t{1'800'000'000'000}; };
        marq::net::StateStore store(options);
    } catch (const marq::Error&) {
    }
    return 0;
}
