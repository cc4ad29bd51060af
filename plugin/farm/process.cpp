// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/farm/process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "core/base/error.h"

extern char** environ;

namespace hairsr::farm {

namespace {

std::vector<char*> cArgv(const std::vector<std::string>& argv) {
    std::vector<char*> out;
    for (const auto& a : argv) out.push_back(const_cast<char*>(a.c_str()));
    out.push_back(nullptr);
    return out;
}

ExitStatus decode(int status) {
    ExitStatus s;
    if (WIFEXITED(status)) {
        s.code = WEXITSTATUS(status);
    } else if (WIFSIGNALED(status)) {
        s.signal = WTERMSIG(status);
        s.code = 128 + s.signal;
    }
    return s;
}

/// Spawns with the given file actions; the child gets default signal dispositions and mask
/// (a parent that blocks or ignores SIGTERM must not pass that on).
pid_t spawn(const std::vector<std::string>& argv, posix_spawn_file_actions_t* fa, bool searchPath) {
    if (argv.empty()) throw ValueError("farm: empty command");
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t none, all;
    sigemptyset(&none);
    sigfillset(&all);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setsigdefault(&attr, &all);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
    auto args = cArgv(argv);
    pid_t pid = -1;
    const int rc = searchPath ? posix_spawnp(&pid, args[0], fa, &attr, args.data(), environ)
                              : posix_spawn(&pid, args[0], fa, &attr, args.data(), environ);
    posix_spawnattr_destroy(&attr);
    if (rc != 0)
        throw IoError(argv[0] + ": cannot start: " + std::strerror(rc) +
                      (searchPath ? " (not found in PATH?)" : ""));
    return pid;
}

}  // namespace

std::string ExitStatus::describe() const {
    if (timedOut) return "timed out";
    if (signal) return "killed by signal " + std::to_string(signal);
    return "exit " + std::to_string(code);
}

ChildProcess ChildProcess::start(const std::vector<std::string>& argv, const std::filesystem::path& log,
                                 bool searchPath) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    ChildProcess c;
    try {
        c.mPid = spawn(argv, &fa, searchPath);
    } catch (...) {
        posix_spawn_file_actions_destroy(&fa);
        throw;
    }
    posix_spawn_file_actions_destroy(&fa);
    return c;
}

void ChildProcess::signal(int sig) const {
    if (mPid > 0) ::kill(mPid, sig);
}

bool ChildProcess::tryWait(ExitStatus& out) {
    if (mPid <= 0) return false;
    int status = 0;
    pid_t r;
    while ((r = ::waitpid(mPid, &status, WNOHANG)) < 0 && errno == EINTR) {
    }
    if (r == 0) return false;
    if (r < 0)
        throw IoError("farm: waiting for process " + std::to_string(mPid) + " failed: " + std::strerror(errno));
    mPid = -1;
    out = decode(status);
    return true;
}

ExitStatus ChildProcess::wait() {
    ExitStatus out;
    if (mPid <= 0) return out;
    int status = 0;
    while (::waitpid(mPid, &status, 0) < 0) {
        if (errno != EINTR)
            throw IoError("farm: waiting for process " + std::to_string(mPid) + " failed: " + std::strerror(errno));
    }
    mPid = -1;
    return decode(status);
}

Captured runCaptured(const std::vector<std::string>& argv, double timeoutSeconds) {
    int outPipe[2], errPipe[2];
    if (pipe2(outPipe, O_CLOEXEC) != 0) throw IoError("farm: pipe failed");
    if (pipe2(errPipe, O_CLOEXEC) != 0) {
        close(outPipe[0]);
        close(outPipe[1]);
        throw IoError("farm: pipe failed");
    }
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&fa, outPipe[1], 1);
    posix_spawn_file_actions_adddup2(&fa, errPipe[1], 2);
    pid_t pid = -1;
    try {
        pid = spawn(argv, &fa, argv[0].find('/') == std::string::npos);
    } catch (...) {
        posix_spawn_file_actions_destroy(&fa);
        for (int fd : {outPipe[0], outPipe[1], errPipe[0], errPipe[1]}) close(fd);
        throw;
    }
    posix_spawn_file_actions_destroy(&fa);
    close(outPipe[1]);
    close(errPipe[1]);

    Captured c;
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(int64_t(timeoutSeconds * 1000));
    pollfd fds[2] = {{outPipe[0], POLLIN, 0}, {errPipe[0], POLLIN, 0}};
    std::string* sinks[2] = {&c.out, &c.err};
    int open = 2;
    bool killed = false;
    char buf[4096];
    while (open > 0) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                              deadline - std::chrono::steady_clock::now())
                              .count();
        if (left <= 0) {
            ::kill(pid, SIGKILL);
            killed = true;
            break;
        }
        const int n = ::poll(fds, 2, int(std::min<int64_t>(left, 1000)));
        if (n < 0 && errno != EINTR) break;
        for (int i = 0; i < 2; ++i) {
            if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
            const ssize_t got = ::read(fds[i].fd, buf, sizeof buf);
            if (got > 0) {
                sinks[i]->append(buf, size_t(got));
            } else if (got == 0 || errno != EINTR) {
                close(fds[i].fd);
                fds[i].fd = -1;
                --open;
            }
        }
    }
    for (auto& f : fds)
        if (f.fd >= 0) close(f.fd);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    c.status = decode(status);
    c.status.timedOut = killed;
    return c;
}

std::string shellQuote(const std::string& s) {
    std::string out = "'";
    for (char ch : s) {
        if (ch == '\'') out += "'\\''";
        else out += ch;
    }
    return out + "'";
}

std::string commandLine(const std::vector<std::string>& argv) {
    std::string line;
    for (const auto& a : argv) {
        const bool plain = !a.empty() && a.find_first_not_of(
                                             "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                             "0123456789_-+=./,:@%") == std::string::npos;
        line += (line.empty() ? "" : " ") + (plain ? a : shellQuote(a));
    }
    return line;
}

}  // namespace hairsr::farm
