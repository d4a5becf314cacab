// The state store's journal (net/journal.cpp): records, CRCs, a torn tail,
// and recovery replaying each record's payload (request tag, batch or script
// registration) into a store opened on it.
#include "fuzz_input.h"
#include "marq/base/error.h"
#include "marq/net/state_store.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::filesystem::path directory = marq::fuzz::scratchDirectory() / "store";
    std::filesystem::remove_all(directory);
    std::filesystem::create_directories(directory);
    std::ofstream(directory / "state.journal", std::ios::binary)
        .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    try {
        (void)marq::net::readJournal(directory / "state.journal");
        marq::net::StoreOptions options;
        options.directory = directory;
        options.sync = false;  // tmpfs: nothing to sync, and 10x the executions
        options.clock = [] { return std::int64_t{1'800'000'000'000}; };
        marq::net::StateStore store(options);
    } catch (const marq::Error&) {
    }
    return 0;
}
