#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>

#include "marq/base/error.h"
#include "marq/net/journal.h"
#include "marq/net/snapshot.h"
#include "marq/net/state_store.h"
#include "marq/net/wire.h"
#include "net_test_util.h"

namespace marq::net {
namespace {

using ::testing::HasSubstr;

Operation addItem(int i) {
    return {OpKind::AddElement,
            "/Game/Items",
            false,
            {},
            "<Item i=\"" + std::to_string(i) + "\" owner=\"ann\"/>",
            {}};
}

// The item numbers in the store, in document order.
std::vector<int> items(const StateStore& store) {
    std::vector<int> out;
    const Result r = store.document().getAttribute("/Game/Items/Item/@i");
    for (const auto& v : r.values) out.push_back(std::stoi(v));
    return out;
}

std::vector<int> iota(int n) {
    std::vector<int> v(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) v[static_cast<std::size_t>(i)] = i;
    return v;
}

void initGame(StateStore& store) {
    ASSERT_TRUE(
        store.apply({OpKind::AddElement, "/", false, {}, "<Game><Items/></Game>", {}}).ok());
}

std::uintmax_t fileSize(const std::filesystem::path& p) { return std::filesystem::file_size(p); }

void truncateTo(const std::filesystem::path& p, std::uintmax_t size) {
    std::filesystem::resize_file(p, size);
}

class PersistenceTest : public ::testing::Test {
protected:
    StoreOptions options(std::uint64_t snapshotEvery = 0) const {
        return StoreOptions{dir.path(), true, snapshotEvery};
    }
    std::filesystem::path journal() const { return dir.path() / "state.journal"; }
    test::ScratchDir dir;
};

TEST_F(PersistenceTest, ReopenReplaysTheJournal) {
    std::string xml;
    {
        StateStore store(options());
        initGame(store);
        for (int i = 0; i < 50; ++i) ASSERT_TRUE(store.apply(addItem(i)).ok());
        // Failed and read-only operations are not journaled.
        EXPECT_FALSE(store.apply({OpKind::RemoveElement, "//Nothing", false, {}, {}, {}}).ok());
        EXPECT_TRUE(store.apply({OpKind::GetElement, "/Game", false, {}, {}, {}}).ok());
        EXPECT_EQ(store.sequence(), 51U);
        xml = store.document().toXml();
    }
    StateStore reopened(options());
    EXPECT_EQ(reopened.document().toXml(), xml);
    EXPECT_EQ(reopened.recovery().replayed, 51U);
    EXPECT_EQ(reopened.recovery().discardedBytes, 0U);
    EXPECT_EQ(reopened.sequence(), 51U);
}

TEST_F(PersistenceTest, TornTailIsDiscardedAndOverwritten) {
    {
        StateStore store(options());
        initGame(store);
        for (int i = 0; i < 20; ++i) ASSERT_TRUE(store.apply(addItem(i)).ok());
    }
    // A power cut in the middle of writing record 21 (item 19).
    truncateTo(journal(), fileSize(journal()) - 7);
    {
        StateStore store(options());
        EXPECT_EQ(items(store), iota(19));
        EXPECT_GT(store.recovery().discardedBytes, 0U);
        // New records must follow the last complete one, not the torn bytes.
        ASSERT_TRUE(store.apply(addItem(19)).ok());
    }
    StateStore store(options());
    EXPECT_EQ(items(store), iota(20));
    EXPECT_EQ(store.recovery().discardedBytes, 0U);
}

TEST_F(PersistenceTest, EveryCutKeepsExactlyTheCompleteRecords) {
    {
        StateStore store(options());
        initGame(store);
        for (int i = 0; i < 8; ++i) ASSERT_TRUE(store.apply(addItem(i)).ok());
    }
    std::string full;
    {
        std::ifstream in(journal(), std::ios::binary);
        full.assign(std::istreambuf_iterator<char>(in), {});
    }
    // Where each record ends.
    std::vector<std::size_t> ends;
    std::size_t pos = kJournalMagic.size();
    for (const JournalRecord& r : readJournal(journal()).records) {
        pos += kJournalRecordHeader + r.payload.size();
        ends.push_back(pos);
    }
    ASSERT_EQ(ends.size(), 9U);
    ASSERT_EQ(ends.back(), full.size());
    const std::filesystem::path cut = dir.path() / "cut.journal";
    for (std::size_t size = 0; size <= full.size(); ++size) {
        {
            std::ofstream out(cut, std::ios::binary | std::ios::trunc);
            out.write(full.data(), static_cast<std::streamsize>(size));
        }
        const JournalContents c = readJournal(cut);
        const auto complete = static_cast<std::size_t>(
            std::upper_bound(ends.begin(), ends.end(), size) - ends.begin());
        ASSERT_EQ(c.records.size(), complete) << "cut at " << size;
        EXPECT_EQ(c.discardedBytes + c.validBytes, size < 8 ? c.discardedBytes : size);
    }
}

TEST_F(PersistenceTest, ZeroFilledTailIsTorn) {
    {
        StateStore store(options());
        initGame(store);
        for (int i = 0; i < 5; ++i) ASSERT_TRUE(store.apply(addItem(i)).ok());
    }
    // The file size grew but the last blocks were never written.
    {
        std::ofstream out(journal(), std::ios::binary | std::ios::app);
        const std::string zeros(300, '\0');
        out.write(zeros.data(), static_cast<std::streamsize>(zeros.size()));
    }
    StateStore store(options());
    EXPECT_EQ(items(store), iota(5));
    EXPECT_EQ(store.recovery().discardedBytes, 300U);
}

TEST_F(PersistenceTest, CorruptionBeforeTheTailIsAnError) {
    {
        StateStore store(options());
        initGame(store);
        for (int i = 0; i < 5; ++i) ASSERT_TRUE(store.apply(addItem(i)).ok());
    }
    {
        std::fstream f(journal(), std::ios::binary | std::ios::in | std::ios::out);
        f.seekp(40);
        f.put('#');
    }
    try {
        StateStore store(options());
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("state.journal: byte 8: record checksum mismatch"));
        EXPECT_THAT(e.what(), HasSubstr("with data after it: corrupt, not torn"));
    }
}

TEST_F(PersistenceTest, PeriodicSnapshotsShortenRecovery) {
    std::string xml;
    {
        StateStore store(options(10));
        initGame(store);
        for (int i = 0; i < 24; ++i) ASSERT_TRUE(store.apply(addItem(i)).ok());
        xml = store.document().toXml();
    }
    StateStore store(options(10));
    EXPECT_EQ(store.document().toXml(), xml);
    EXPECT_EQ(store.recovery().snapshotSeq, 20U);
    EXPECT_EQ(store.recovery().replayed, 5U);
    EXPECT_EQ(store.sequence(), 25U);
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "state.snapshot.tmp"));
}

TEST_F(PersistenceTest, CrashBetweenSnapshotAndJournalReset) {
    std::string xml;
    const std::filesystem::path saved = dir.path() / "saved.journal";
    {
        StateStore store(options());
        initGame(store);
        for (int i = 0; i < 10; ++i) ASSERT_TRUE(store.apply(addItem(i)).ok());
        std::filesystem::copy_file(journal(), saved);
        store.snapshot();
        xml = store.document().toXml();
    }
    // As if the new, empty journal never made it: the old one is still there.
    std::filesystem::rename(saved, journal());
    {
        StateStore store(options());
        EXPECT_EQ(store.document().toXml(), xml);
        EXPECT_EQ(store.recovery().snapshotSeq, 11U);
        EXPECT_EQ(store.recovery().replayed, 0U);
        ASSERT_TRUE(store.apply(addItem(10)).ok());
    }
    StateStore store(options());
    EXPECT_EQ(items(store), iota(11));
}

TEST_F(PersistenceTest, DamagedSnapshotIsAnError) {
    {
        StateStore store(options());
        initGame(store);
        store.snapshot();
    }
    {
        std::fstream f(dir.path() / "state.snapshot",
                       std::ios::binary | std::ios::in | std::ios::out);
        f.seekp(30);
        f.put('#');
    }
    EXPECT_THROW(StateStore store(options()), Error);
}

TEST_F(PersistenceTest, ScriptChangesAreJournaledAsOperations) {
    {
        StateStore store(options());
        initGame(store);
        ASSERT_TRUE(store
                        .registerScript(R"(<ActionAnd name="spawn">
              <ActionExecute operation="addElement" xpath="/Game/Items" value="&lt;Item i='0'/&gt;"/>
              <ActionExecute operation="addAttribute" xpath="/Game" name="spawned" value="yes"/>
            </ActionAnd>)")
                        .ok());
        ASSERT_TRUE(store.invokeScript("spawn").ok());
    }
    // Replay applies what the script did, without running it: the script is
    // registered again (its registration is a unit of its own) and, run once
    // more, finds "spawned" there already.
    StateStore store(options());
    EXPECT_EQ(items(store), iota(1));
    EXPECT_EQ(store.document().getAttribute("/Game/@spawned").values.at(0), "yes");
    EXPECT_EQ(store.sequence(), 3U) << "document, registration, invocation";
    EXPECT_EQ(store.invokeScript("spawn").status, Status::ConditionFailed);
    EXPECT_EQ(items(store), iota(1)) << "the failed run was undone";
}

std::string spawnScript(const std::string& name, int item) {
    return "<ActionExecute name='" + name +
           "' operation='addElement' xpath='/Game/Items' value=\"&lt;Item i='" +
           std::to_string(item) + "'/&gt;\"/>";
}

// A script registered before a restart can be invoked after it, whether its
// registration is in the journal or in a snapshot; the latest one of a name wins.
TEST_F(PersistenceTest, RegisteredScriptsSurviveRestartsThroughJournalAndSnapshot) {
    {
        StateStore store(options());
        initGame(store);
        ASSERT_TRUE(store.registerScript(spawnScript("a", 1)).ok());
        EXPECT_FALSE(store.registerScript("<ActionXor name='bad'/>").ok());
        EXPECT_EQ(store.sequence(), 2U) << "a refused script is no unit";
    }
    {
        StateStore store(options());
        EXPECT_EQ(store.scripts().size(), 1U);
        ASSERT_TRUE(store.invokeScript("a").ok());
        // Replaced, then snapshotted, then one more after the snapshot.
        ASSERT_TRUE(store.registerScript(spawnScript("a", 2)).ok());
        ASSERT_TRUE(store.registerScript(spawnScript("b", 3)).ok());
        store.snapshot();
        ASSERT_TRUE(store.registerScript(spawnScript("c", 4)).ok());
    }
    StateStore store(options());
    EXPECT_EQ(store.recovery().replayed, 1U) << "only c comes from the journal";
    EXPECT_EQ(store.scripts().size(), 3U);
    for (const char* name : {"a", "b", "c"}) ASSERT_TRUE(store.invokeScript(name).ok()) << name;
    EXPECT_EQ(items(store), (std::vector<int>{1, 2, 3, 4}));
}

// The crash between writing state.scripts and the snapshot: the scripts file
// is ahead of the snapshot, and the journal registers the same scripts again
// in order, ending with the newest of each name.
TEST_F(PersistenceTest, ScriptsFileAheadOfTheSnapshotStaysConsistent) {
    std::filesystem::path saved;
    {
        StateStore store(options());
        initGame(store);
        ASSERT_TRUE(store.registerScript(spawnScript("a", 1)).ok());
        store.snapshot();
        ASSERT_TRUE(store.registerScript(spawnScript("a", 2)).ok());
        ASSERT_TRUE(store.registerScript(spawnScript("a", 3)).ok());
        // What a snapshot now would leave if it died after state.scripts:
        // that file new, the snapshot and journal old.
        std::filesystem::copy_file(dir.path() / "state.snapshot", dir.path() / "old.snapshot");
        std::filesystem::copy_file(journal(), dir.path() / "old.journal");
        store.snapshot();
    }
    std::filesystem::rename(dir.path() / "old.snapshot", dir.path() / "state.snapshot");
    std::filesystem::rename(dir.path() / "old.journal", journal());
    StateStore store(options());
    EXPECT_EQ(store.recovery().replayed, 2U);
    ASSERT_TRUE(store.invokeScript("a").ok());
    EXPECT_EQ(items(store), std::vector<int>{3});
}

// Sessions are remembered (for exactly-once) until idle for sessionIdle; the
// choice depends only on journaled times and the clock, so a restart — from
// the journal or from a snapshot — forgets exactly the same sessions.
TEST_F(PersistenceTest, IdleSessionsAreForgottenAndRestartsAgree) {
    std::int64_t now = 1'000'000;
    StoreOptions o = options();
    o.sessionIdle = std::chrono::seconds(60);
    o.clock = [&now] { return now; };
    const auto tagged = [](StateStore& store, const std::string& session, std::uint64_t id,
                           int item) {
        const RequestTag tag{session, id};
        const Operation op = addItem(item);
        ASSERT_TRUE(store.applyBatch(std::span<const Operation>(&op, 1), {}, &tag).ok());
    };
    {
        StateStore store(o);
        initGame(store);
        for (int i = 0; i < 100; ++i) tagged(store, "once-" + std::to_string(i), 7, i);
        now += 30'000;
        tagged(store, "kiosk", 41, 100);
        EXPECT_EQ(store.sessionCount(), 101U);
        EXPECT_EQ(store.expireIdleSessions(), 0U) << "nobody idle for 60 s yet";
    }
    now += 40'000;  // the one-shot sessions are 70 s idle, the kiosk 40 s
    {
        StateStore fromJournal(o);
        EXPECT_EQ(fromJournal.sessionCount(), 1U);
        EXPECT_EQ(fromJournal.lastRequest("kiosk"), 41U);
        EXPECT_TRUE(fromJournal.isSettled("kiosk", 41));
        EXPECT_EQ(fromJournal.lastRequest("once-3"), 0U);
        EXPECT_FALSE(fromJournal.isSettled("once-3", 7)) << "forgotten with its session";
        fromJournal.snapshot();
    }
    {
        StateStore fromSnapshot(o);
        EXPECT_EQ(fromSnapshot.recovery().replayed, 0U);
        EXPECT_EQ(fromSnapshot.sessionCount(), 1U);
        EXPECT_EQ(fromSnapshot.lastRequest("kiosk"), 41U);
        tagged(fromSnapshot, "kiosk", 42, 101);
    }
    now += 59'000;  // the kiosk's last unit is 59 s old: still remembered
    {
        StateStore store(o);
        EXPECT_EQ(store.lastRequest("kiosk"), 42U);
        now += 2'000;
        EXPECT_EQ(store.expireIdleSessions(), 1U);
        EXPECT_EQ(store.sessionCount(), 0U);
    }
    EXPECT_EQ(items(StateStore(o)).size(), 102U) << "forgetting sessions changes no state";
}

// Which requests were applied is kept exactly, not as a high-water mark: a
// request lost on its way (with a killed server) while a newer one of its
// session was applied is not settled, from memory, from the journal and
// from a snapshot. Ids below the client's answered-below floor are forgotten.
TEST_F(PersistenceTest, AppliedRequestsAreKeptExactlyAcrossRestarts) {
    const auto tagged = [](StateStore& store, std::uint64_t id, std::uint64_t answeredBelow,
                           int item) {
        const RequestTag tag{"kiosk", id, 0, answeredBelow};
        const Operation op = addItem(item);
        ASSERT_TRUE(store.applyBatch(std::span<const Operation>(&op, 1), {}, &tag).ok());
    };
    const auto settled = [](const StateStore& store) {
        std::vector<std::uint64_t> ids;
        for (std::uint64_t id = 1; id <= 12; ++id)
            if (store.isSettled("kiosk", id)) ids.push_back(id);
        return ids;
    };
    const std::vector<std::uint64_t> expected{1, 2, 3, 4, 5, 7, 9, 10};
    {
        StateStore store(options());
        initGame(store);
        tagged(store, 5, 5, 1);  // 1-4 answered (reads, say): below the floor
        tagged(store, 7, 5, 2);  // 6 is lost on its way
        tagged(store, 9, 5, 3);  // so is 8
        tagged(store, 10, 5, 4);
        EXPECT_EQ(settled(store), expected);
        EXPECT_EQ(store.lastRequest("kiosk"), 10U);
    }
    {
        StateStore fromJournal(options());
        EXPECT_EQ(settled(fromJournal), expected);
        fromJournal.snapshot();
    }
    {
        StateStore fromSnapshot(options());
        EXPECT_EQ(fromSnapshot.recovery().replayed, 0U);
        EXPECT_EQ(settled(fromSnapshot), expected);
        EXPECT_EQ(fromSnapshot.lastRequest("kiosk"), 10U);
        tagged(fromSnapshot, 6, 6, 5);  // 6 arrives at last, and 5 was answered
        EXPECT_EQ(settled(fromSnapshot), (std::vector<std::uint64_t>{1, 2, 3, 4, 5, 6, 7, 9, 10}));
        fromSnapshot.snapshot();
    }
    StateStore again(options());
    EXPECT_EQ(settled(again), (std::vector<std::uint64_t>{1, 2, 3, 4, 5, 6, 7, 9, 10}));
    EXPECT_FALSE(again.isSettled("kiosk", 8));
    EXPECT_EQ(items(again).size(), 5U);
}

// Journals and sessions files of earlier versions kept only the highest
// request id; they are read as "everything up to it applied", as before.
TEST(RequestTag, OlderTagsReadAsAHighWaterMark) {
    const RequestTag now{"kiosk", 9, 1234, 4};
    RequestTag back;
    const std::string bytes = encodeRequestTag(now);
    EXPECT_EQ(decodeRequestTag(bytes, back), bytes.size());
    EXPECT_EQ(back, now);
    // 'U' 1 session:str id:u64 unixMs:i64, as session 4 wrote them.
    std::string older = bytes.substr(0, bytes.size() - 8);
    older[0] = 'U';
    EXPECT_EQ(decodeRequestTag(older, back), older.size());
    EXPECT_EQ(back.request, 9U);
    EXPECT_EQ(back.unixMs, 1234);
    EXPECT_EQ(back.answeredBelow, 9U);
}

// A journal write that fails (here: the file size limit, as a full disk
// would) leaves memory ahead of the disk: the store refuses further work and a
// restart recovers exactly what was acknowledged.
TEST_F(PersistenceTest, FailedJournalWriteStopsTheStore) {
    std::string acknowledged;
    {
        StateStore store(options());
        initGame(store);
        for (int i = 0; i < 3; ++i) ASSERT_TRUE(store.apply(addItem(i)).ok());
        acknowledged = store.document().toXml();

        rlimit old{};
        ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
        const auto previous = ::signal(SIGXFSZ, SIG_IGN);  // get EFBIG, not a signal
        rlimit small = old;
        small.rlim_cur = fileSize(journal()) + 40;
        ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
        Operation big = addItem(3);
        big.value = "<Item i=\"3\" note=\"" + std::string(200, 'x') + "\"/>";
        EXPECT_THROW(store.apply(big), Error);
        ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &old), 0);
        ::signal(SIGXFSZ, previous);
        try {
            store.apply(addItem(4));
            ADD_FAILURE() << "the store kept working after a failed journal write";
        } catch (const Error& e) {
            EXPECT_THAT(e.what(), HasSubstr("restart to recover"));
        }
    }
    StateStore store(options());
    EXPECT_EQ(store.document().toXml(), acknowledged);
    EXPECT_GT(store.recovery().discardedBytes, 0U);  // the partial record
}

// Numbers for docs/state.md: acknowledged (fdatasync'ed) units per second on
// this machine, and recovery time of a 10k-unit journal.
TEST_F(PersistenceTest, Measurements) {
    constexpr int kSynced = 300;
    constexpr int kReplayed = 10000;
    {
        StateStore store(options());
        initGame(store);
        const auto start = std::chrono::steady_clock::now();
        for (int i = 0; i < kSynced; ++i) ASSERT_TRUE(store.apply(addItem(i)).ok());
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf("journal with fdatasync: %.0f acknowledged ops/s (%.2f ms each)\n", kSynced / s,
                    1000.0 * s / kSynced);
    }
    const test::ScratchDir other;
    {
        StateStore store(StoreOptions{other.path(), false, 0});
        initGame(store);
        const auto start = std::chrono::steady_clock::now();
        for (int i = 0; i < kReplayed; ++i) ASSERT_TRUE(store.apply(addItem(i)).ok());
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf("journal without fdatasync: %.0f ops/s\n", kReplayed / s);
    }
    StateStore recovered(StoreOptions{other.path(), true, 0});
    EXPECT_EQ(recovered.recovery().replayed, static_cast<std::size_t>(kReplayed + 1));
    std::printf("recovery of %d journaled ops (%ju bytes): %.1f ms\n", kReplayed,
                fileSize(other.path() / "state.journal"),
                static_cast<double>(recovered.recovery().duration.count()) / 1000.0);
    const auto start = std::chrono::steady_clock::now();
    recovered.snapshot();
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    std::printf("snapshot of %ju bytes: %.1f ms\n", fileSize(other.path() / "state.snapshot"), ms);
    StateStore fromSnapshot(StoreOptions{other.path(), true, 0});
    std::printf("recovery from that snapshot: %.1f ms\n",
                static_cast<double>(fromSnapshot.recovery().duration.count()) / 1000.0);
    EXPECT_EQ(items(fromSnapshot), iota(kReplayed));
}

}  // namespace
}  // namespace marq::net
