// SPDX-License-Identifier: GPL-3.0-or-later
// AtomicFile: temporary names carry the pid; the temporaries a killed process left for the
// same target are removed by the next AtomicFile of that target, and nothing else is.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/base/atomic_file.h"

namespace hairsr {
namespace {
namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
protected:
    void SetUp() override {
        mDir = fs::temp_directory_path() / ("hairsr_atomic_" + std::to_string(::getpid()));
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }
    size_t entries() const {
        return size_t(std::distance(fs::directory_iterator(mDir), fs::directory_iterator()));
    }
    /// Forks a child that creates the temporary file of `target` (as a writer would) and then
    /// waits to be killed. Returns its pid; `temp` receives the temporary's path.
    pid_t childWriting(const fs::path& target, fs::path& temp) {
        int fds[2];
        EXPECT_EQ(::pipe(fds), 0);
        std::fflush(nullptr);
        const pid_t pid = ::fork();
        if (pid == 0) {
            ::close(fds[0]);
            AtomicFile f(target);
            std::ofstream(f.tempPath()) << "half a cache";
            const std::string p = f.tempPath().string();
            if (::write(fds[1], p.data(), p.size()) < 0) ::_exit(2);
            ::close(fds[1]);
            for (;;) ::pause();  // killed with SIGKILL: no destructor runs
        }
        ::close(fds[1]);
        std::string p;
        char buf[4096];
        ssize_t n;
        while ((n = ::read(fds[0], buf, sizeof buf)) > 0) p.append(buf, size_t(n));
        ::close(fds[0]);
        temp = p;
        return pid;
    }
    fs::path mDir;
};

TEST_F(AtomicFileTest, TempNameCarriesThePid) {
    AtomicFile f(mDir / "out.abc");
    const std::string name = f.tempPath().filename().string();
    EXPECT_EQ(name.rfind(".out.abc.tmp-" + std::to_string(::getpid()) + "-", 0), 0u) << name;
    EXPECT_EQ(f.tempPath().parent_path(), mDir);
}

TEST_F(AtomicFileTest, KilledWritersTemporaryIsRemovedByTheNextRun) {
    const fs::path target = mDir / "out.abc";
    fs::path temp;
    const pid_t pid = childWriting(target, temp);
    ASSERT_FALSE(temp.empty());
    ASSERT_TRUE(fs::exists(temp));
    // While the writer lives its temporary stays.
    { AtomicFile other(target); }
    EXPECT_TRUE(fs::exists(temp));
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status));
    EXPECT_TRUE(fs::exists(temp));  // kill -9 left it
    {
        AtomicFile next(target);
        EXPECT_FALSE(fs::exists(temp));  // the next run for the same target cleaned it
        std::ofstream(next.tempPath()) << "complete";
        next.commit();
    }
    EXPECT_TRUE(fs::exists(target));
    EXPECT_EQ(entries(), 1u);
}

TEST_F(AtomicFileTest, OtherTargetsAndHostsAreLeftAlone) {
    fs::path temp;
    const pid_t pid = childWriting(mDir / "b.abc", temp);
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    // A temporary of another host (a shared file system) with a pid that does not exist here.
    const fs::path foreign = mDir / ".a.abc.tmp-999999999-0.otherhost";
    std::ofstream(foreign) << "x";
    // Not a temporary name at all.
    const fs::path lookalike = mDir / ".a.abc.tmp-notapid";
    std::ofstream(lookalike) << "x";
    EXPECT_EQ(AtomicFile::removeStaleTemporaries(mDir / "a.abc"), 0);
    EXPECT_TRUE(fs::exists(temp));  // b.abc's: another target
    EXPECT_TRUE(fs::exists(foreign));
    EXPECT_TRUE(fs::exists(lookalike));
    EXPECT_EQ(AtomicFile::removeStaleTemporaries(mDir / "b.abc"), 1);
    EXPECT_FALSE(fs::exists(temp));
}

TEST_F(AtomicFileTest, UncommittedTemporaryIsRemoved) {
    fs::path temp;
    {
        AtomicFile f(mDir / "c.abc");
        temp = f.tempPath();
        std::ofstream(temp) << "x";
    }
    EXPECT_FALSE(fs::exists(temp));
    EXPECT_EQ(entries(), 0u);
}

}  // namespace
}  // namespace hairsr
