// SPDX-License-Identifier: GPL-3.0-or-later
// Every reader refuses what is not a regular, readable file with one IoError naming it: a FIFO
// (which would block a read forever), a directory, a character device, a symlink loop, a file
// without read permission. Covers the strand formats, the curve cache, meshes, scenes, PNG
// images and the shared check (core/base/input_file.h). Each read runs under a 20 s alarm so
// that a reader that blocks fails the test instead of hanging it.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <functional>

#include "core/base/error.h"
#include "core/base/input_file.h"
#include "io/alembic/curve_cache.h"
#include "io/curves/curve_formats.h"
#include "io/image/png.h"
#include "io/mesh/mesh_import.h"
#include "io/scene/scene_file.h"
#include "tests/io/curves/test_util.h"

namespace hairsr {
namespace {
namespace fs = std::filesystem;

/// The IoError message of `read(path)` ("" when it did not throw one); fails the test for any
/// other outcome. Runs in a child process under alarm(20): a read that blocks is reported.
std::string ioErrorOf(const std::function<void()>& read) {
    int fds[2];
    if (::pipe(fds) != 0) return "pipe failed";
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::close(fds[0]);
        ::alarm(20);
        std::string msg;
        int code = 0;
        try {
            read();
            code = 3;
        } catch (const IoError& e) {
            msg = e.what();
        } catch (const std::exception& e) {
            msg = std::string("not an IoError: ") + e.what();
            code = 4;
        }
        if (!msg.empty() && ::write(fds[1], msg.data(), msg.size()) < 0) code = 5;
        ::_exit(code);
    }
    ::close(fds[1]);
    std::string msg;
    char buf[512];
    ssize_t n;
    while ((n = ::read(fds[0], buf, sizeof buf)) > 0) msg.append(buf, size_t(n));
    ::close(fds[0]);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (WIFSIGNALED(status))
        ADD_FAILURE() << "the reader was killed by signal " << WTERMSIG(status)
                      << (WTERMSIG(status) == SIGALRM ? " (it blocked)" : "");
    else if (WEXITSTATUS(status) == 3)
        ADD_FAILURE() << "the reader did not throw";
    else if (WEXITSTATUS(status) != 0)
        ADD_FAILURE() << msg;
    return msg;
}

/// Every reader of the library, by name.
std::vector<std::pair<std::string, std::function<void(const fs::path&)>>> readers() {
    return {
        {"readCurves auto", [](const fs::path& p) { readCurves(p); }},
        {"readCurves hair", [](const fs::path& p) { readCurves(p, CurveFormat::CyHair); }},
        {"readCurves data", [](const fs::path& p) { readCurves(p, CurveFormat::UscData); }},
        {"readCurves tfx", [](const fs::path& p) { readCurves(p, CurveFormat::TressFx); }},
        {"readCurves obj", [](const fs::path& p) { readCurves(p, CurveFormat::ObjPolylines); }},
        {"detectCurveFormat", [](const fs::path& p) { detectCurveFormat(p); }},
        {"CurveCacheReader", [](const fs::path& p) { CurveCacheReader r(p); }},
        {"readMesh", [](const fs::path& p) { readMesh(p); }},
        {"listMeshObjects", [](const fs::path& p) { listMeshObjects(p); }},
        {"loadScene", [](const fs::path& p) { loadScene(p); }},
        {"readPng", [](const fs::path& p) { readPng(p); }},
        {"checkInputFile", [](const fs::path& p) { checkInputFile(p); }},
    };
}

class InputFiles : public test::TempDirTest {
protected:
    /// Every reader on `p` gives an IoError that starts with the path and contains `reason`.
    void expectAllRefuse(const fs::path& p, const std::string& reason) {
        for (const auto& [name, read] : readers()) {
            const std::string msg = ioErrorOf([&, fn = read] { fn(p); });
            EXPECT_EQ(msg.rfind(p.string() + ": ", 0), 0u) << name << ": " << msg;
            EXPECT_NE(msg.find(reason), std::string::npos) << name << ": " << msg;
            EXPECT_EQ(msg.find('\n'), std::string::npos) << name << ": " << msg;
        }
    }
};

TEST_F(InputFiles, FifoIsRefusedWithoutBlocking) {
    const fs::path p = path("groom.abc");
    ASSERT_EQ(::mkfifo(p.c_str(), 0644), 0);
    expectAllRefuse(p, "FIFO");
    // Nothing was written into the FIFO's folder.
    EXPECT_EQ(std::distance(fs::directory_iterator(p.parent_path()), fs::directory_iterator()), 1);
}

TEST_F(InputFiles, DirectoryIsRefused) {
    const fs::path p = path("groom.hair");
    fs::create_directories(p);
    expectAllRefuse(p, "directory");
}

TEST_F(InputFiles, CharacterDeviceIsRefused) {
    expectAllRefuse("/dev/zero", "character device");
}

TEST_F(InputFiles, SymlinkLoopIsNamed) {
    const fs::path a = path("a.json"), b = path("b.json");
    fs::create_symlink(b, a);
    fs::create_symlink(a, b);
    expectAllRefuse(a, "symbolic links");
}

TEST_F(InputFiles, MissingFileIsNamed) {
    expectAllRefuse(path("missing.tfx"), "no such file");
}

TEST_F(InputFiles, FileWithoutReadPermissionIsNamed) {
    const fs::path p = path("locked.hair");
    test::writeBytes(p, std::vector<char>(256, 'x'));
    ASSERT_EQ(::chmod(p.c_str(), 0), 0);
    ASSERT_EQ(::chmod(p.parent_path().c_str(), 0755), 0);
    // root reads any file: drop to an unprivileged user in the child (nobody) to see the
    // refusal a user sees.
    for (const auto& [name, read] : readers()) {
        const std::string msg = ioErrorOf([&, fn = read] {
            if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0))
                throw std::runtime_error("cannot drop to uid 65534");
            fn(p);
        });
        EXPECT_EQ(msg.rfind(p.string() + ": ", 0), 0u) << name << ": " << msg;
        EXPECT_NE(msg.find("permission denied"), std::string::npos) << name << ": " << msg;
    }
}

TEST_F(InputFiles, RegularFileStillReads) {
    const fs::path p = path("g.hair");
    std::mt19937 rng(5);
    writeCurves(p, test::randomStrands(rng, 3, 2, 5, false));
    EXPECT_EQ(readCurves(p).strandCount(), 3u);
    EXPECT_EQ(checkInputFile(p), fs::file_size(p));
    // Through a symlink too.
    fs::create_symlink(p, path("link.hair"));
    EXPECT_EQ(readCurves(path("link.hair")).strandCount(), 3u);
}

TEST(ShortForMessage, CutsLongValuesAndControlCharacters) {
    EXPECT_EQ(shortForMessage("abc"), "abc");
    EXPECT_EQ(shortForMessage("a\nb"), "a?b");
    const std::string big(100000000, 'x');
    const std::string s = shortForMessage(big, 10);
    EXPECT_EQ(s, "xxxxxxxxxx... (100000000 bytes)");
}

}  // namespace
}  // namespace hairsr
