// SPDX-License-Identifier: GPL-3.0-or-later
// Child processes started from an argument vector (posix_spawn; never a shell string), for
// the farm's scheduler commands (sbatch, scontrol, scancel) and the steps of a plan.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace hairsr::farm {

/// What a finished child did.
struct ExitStatus {
    int code = -1;    ///< exit code, or 128 + signal when it was killed by a signal
    int signal = 0;   ///< the signal that ended it, 0 when it exited
    bool timedOut = false;
    bool ok() const { return code == 0 && signal == 0 && !timedOut; }
    std::string describe() const;  ///< "exit 1", "killed by signal 9", "timed out"
};

/// A started child. Not copyable; the destructor does not wait (call wait()).
class ChildProcess {
public:
    /// Starts `argv` (argv[0] a path, or a bare name searched in PATH when `searchPath`),
    /// stdin from /dev/null, stdout and stderr appended to `log` (created 0644). Throws
    /// IoError naming the program when it cannot be started.
    static ChildProcess start(const std::vector<std::string>& argv, const std::filesystem::path& log,
                              bool searchPath = false);
    ChildProcess() = default;
    ChildProcess(ChildProcess&& o) noexcept : mPid(o.mPid) { o.mPid = -1; }
    ChildProcess& operator=(ChildProcess&& o) noexcept {
        mPid = o.mPid;
        o.mPid = -1;
        return *this;
    }
    ChildProcess(const ChildProcess&) = delete;
    ChildProcess& operator=(const ChildProcess&) = delete;

    pid_t pid() const { return mPid; }
    /// Sends `sig` (no-op once waited for).
    void signal(int sig) const;
    /// True when the child has ended (reaped into `out`); false while it runs. Never blocks.
    bool tryWait(ExitStatus& out);
    /// Blocks until the child ends.
    ExitStatus wait();
    bool running() const { return mPid > 0; }

private:
    pid_t mPid = -1;
};

/// Output of a short command run to completion.
struct Captured {
    ExitStatus status;
    std::string out, err;
};

/// Runs `argv` (a bare argv[0] is searched in PATH) with stdin from /dev/null, collects its
/// stdout and stderr, and kills it (SIGKILL) after `timeoutSeconds`: scheduler clients hang
/// forever when their daemons are gone. Throws IoError when it cannot be started.
Captured runCaptured(const std::vector<std::string>& argv, double timeoutSeconds);

/// `argv` as one line for logs and --dry-run, each word quoted for a POSIX shell when it
/// needs it (what a user could paste; never executed by hairsr itself).
std::string commandLine(const std::vector<std::string>& argv);

/// `s` as one word for a POSIX shell: 'single quoted', with ' written as '\''.
std::string shellQuote(const std::string& s);

}  // namespace hairsr::farm
