// The journal check of marq/base/log.h: "<N>" prefixes only when
// JOURNAL_STREAM names stderr's own file (systemd.exec(5)).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "marq/base/log.h"
#include "support/alloc_counter.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;

std::string deviceInode(const fs::path& file) {
    struct stat status {};
    EXPECT_EQ(::stat(file.c_str(), &status), 0) << file;
    return std::to_string(status.st_dev) + ":" + std::to_string(status.st_ino);
}

fs::path scratchFile(const std::string& name) {
    fs::path file =
        fs::path(testing::TempDir()) / ("marq_test_log_" + std::to_string(::getpid()) + "_" + name);
    std::ofstream(file).flush();
    return file;
}

std::string readAll(const fs::path& file) {
    std::ifstream in(file);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

// Runs `marq` with a command it refuses (one error line), stderr on `stderrFile`
// and JOURNAL_STREAM=journalStream; returns what it wrote to stderr.
std::string marqStderr(const fs::path& stderrFile, const std::string& journalStream) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderrFile.c_str(),
                                     O_WRONLY | O_TRUNC, 0);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    std::vector<std::string> env = {"JOURNAL_STREAM=" + journalStream};
    for (char** entry = environ; *entry != nullptr; ++entry) {
        std::string_view text(*entry);
        if (!text.starts_with("JOURNAL_STREAM=") && !text.starts_with("MARQ_LOG_LEVEL=")) {
            env.emplace_back(text);
        }
    }
    std::vector<char*> envp;
    for (std::string& entry : env) envp.push_back(entry.data());
    envp.push_back(nullptr);
    std::string program = MARQ_BINARY;
    std::string command = "no-such-command";
    std::vector<char*> argv = {program.data(), command.data(), nullptr};
    // A cross build's marq runs through qemu-user: a machine need not have
    // binfmt_misc set up for arm64 (a fresh Debian 12 has not).
    std::string emulator = MARQ_EMULATOR;
    if (!emulator.empty()) argv.insert(argv.begin(), emulator.data());
    pid_t pid = 0;
    int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    EXPECT_EQ(spawned, 0) << program;
    int status = 0;
    EXPECT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) != 0) << "status " << status;
    return readAll(stderrFile);
}

TEST(JournalStream, MatchesOnlyTheFileOpenOnTheDescriptor) {
    fs::path mine = scratchFile("mine");
    fs::path other = scratchFile("other");
    int fd = ::open(mine.c_str(), O_WRONLY);
    ASSERT_GE(fd, 0);
    EXPECT_TRUE(marq::isJournalStream(fd, deviceInode(mine).c_str()));
    EXPECT_FALSE(marq::isJournalStream(fd, deviceInode(other).c_str()));
    EXPECT_FALSE(marq::isJournalStream(fd, nullptr));
    ::close(fd);
    fs::remove(mine);
    fs::remove(other);
}

TEST(JournalStream, MalformedValuesNameNothing) {
    fs::path mine = scratchFile("malformed");
    int fd = ::open(mine.c_str(), O_WRONLY);
    ASSERT_GE(fd, 0);
    std::string good = deviceInode(mine);
    std::string device = good.substr(0, good.find(':'));
    std::string inode = good.substr(good.find(':') + 1);
    for (const std::string& bad :
         {std::string(), std::string("1"), device + inode, device + ":", ":" + inode,
          device + ":" + inode + "x", "-" + device + ":" + inode, device + ": " + inode}) {
        EXPECT_FALSE(marq::isJournalStream(fd, bad.c_str())) << "'" << bad << "'";
    }
    ::close(fd);
    EXPECT_FALSE(marq::isJournalStream(fd, good.c_str())) << "a closed descriptor";
    fs::remove(mine);
}

TEST(JournalStream, PrefixesOnlyWhenStderrIsTheNamedStream) {
    fs::path stderrFile = scratchFile("stderr");
    fs::path other = scratchFile("elsewhere");
    // Stderr redirected away from the stream JOURNAL_STREAM names: a plain line.
    std::string redirected = marqStderr(stderrFile, deviceInode(other));
    EXPECT_TRUE(redirected.starts_with("marq: error: ")) << redirected;
    // Stderr is the named file: journald's priority prefix (3 = error).
    std::string journal = marqStderr(stderrFile, deviceInode(stderrFile));
    EXPECT_TRUE(journal.starts_with("<3>")) << journal;
    fs::remove(stderrFile);
    fs::remove(other);
}

// Capture's next() logs its rate-limited drop warning from the frame path,
// which must not allocate: a line is written whole, without a heap copy.
TEST(LogLine, WritesOneWholeLineWithoutAllocating) {
    int pipeFds[2];
    ASSERT_EQ(::pipe(pipeFds), 0);
    const int savedStderr = ::dup(STDERR_FILENO);
    ::dup2(pipeFds[1], STDERR_FILENO);
    marq::logLine(marq::LogLevel::Warning, "warm-up");  // decides journal or not, once
    marq::test::startCountingAllocations();
    marq::logLine(marq::LogLevel::Warning, "v4l2:/dev/video0: 3 frame(s) dropped");
    const long allocations = marq::test::stopCountingAllocations();
    ::dup2(savedStderr, STDERR_FILENO);
    ::close(savedStderr);
    ::close(pipeFds[1]);
    char text[256] = {};
    const ssize_t got = ::read(pipeFds[0], text, sizeof text - 1);
    ::close(pipeFds[0]);
    EXPECT_EQ(allocations, 0);
    ASSERT_GT(got, 0);
    const std::string written(text, static_cast<std::size_t>(got));
    EXPECT_TRUE(written.ends_with("warning: v4l2:/dev/video0: 3 frame(s) dropped\n") ||
                written.ends_with("<4>v4l2:/dev/video0: 3 frame(s) dropped\n"))
        << written;
}

}  // namespace
