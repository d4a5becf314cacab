#pragma once
// Runs a program as a user would, capturing its exit status and output.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

namespace marq::testing {

struct ProgramResult {
    int exitCode = -1;  ///< -1 when killed by a signal
    int signal = 0;
    std::string out, err;
};

inline std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Programs under test are the build's, which a cross build runs through
/// qemu-user; a tool of the machine (curl, openssl) runs as it is.
enum class Runs { UnderTest, OnThisMachine };

/// Starts `args` with extra environment variables; stdout/stderr go to files
/// under TempDir. Returns the pid; finish with waitProgram().
inline pid_t startProgram(const std::vector<std::string>& args,
                          const std::map<std::string, std::string>& env, const std::string& tag,
                          Runs runs = Runs::UnderTest) {
    const std::string dir = ::testing::TempDir();
    const std::string outPath = dir + "/" + tag + ".out", errPath = dir + "/" + tag + ".err";
    const pid_t pid = fork();
    if (pid == 0) {
        const int out = ::open(outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int err = ::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int in = ::open("/dev/null", O_RDONLY);
        dup2(in, 0);
        dup2(out, 1);
        dup2(err, 2);
        ::unsetenv("JOURNAL_STREAM");
        for (const auto& [key, value] : env) ::setenv(key.c_str(), value.c_str(), 1);
        std::vector<char*> argv;
        // Cross builds run the programs under test through qemu-user.
        static std::string emulator = MARQ_EMULATOR;
        if (!emulator.empty() && runs == Runs::UnderTest) argv.push_back(emulator.data());
        for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        execv(argv[0], argv.data());
        _exit(127);
    }
    return pid;
}

inline ProgramResult waitProgram(pid_t pid, const std::string& tag) {
    int status = 0;
    waitpid(pid, &status, 0);
    ProgramResult result;
    if (WIFEXITED(status)) result.exitCode = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
    const std::string dir = ::testing::TempDir();
    result.out = slurp(dir + "/" + tag + ".out");
    result.err = slurp(dir + "/" + tag + ".err");
    return result;
}

inline ProgramResult runProgram(const std::vector<std::string>& args,
                                const std::map<std::string, std::string>& env = {},
                                Runs runs = Runs::UnderTest) {
    const std::string tag = "run" + std::to_string(::getpid());
    return waitProgram(startProgram(args, env, tag, runs), tag);
}

}  // namespace marq::testing
