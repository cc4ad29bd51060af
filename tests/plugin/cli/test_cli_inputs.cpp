// SPDX-License-Identifier: GPL-3.0-or-later
// Issue 16's input/output reproducers, run through the real tools: a damaged cache, a full disk
// (a small tmpfs, or a file size limit), a cache claiming 2^31-1 samples, a FIFO, a symlink
// loop, an unreadable file, hostile scene files, and the temporary file a kill -9 leaves.
// Each must give one clear error line and exit code 1: no crash, no hang (every command runs
// under `timeout`), no output left behind, and the input files unchanged (compared by hash).
#include <gtest/gtest.h>
#include <hdf5.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;

namespace {

struct Result {
    int code = -1;
    std::string out, err;
};

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// FNV-1a of a file's bytes: inputs must be untouched by a failed run.
uint64_t hashOf(const fs::path& p) {
    uint64_t h = 1469598103934665603ull;
    for (unsigned char c : slurp(p)) h = (h ^ c) * 1099511628211ull;
    return h;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }
std::string hairsr() { return std::string(HAIRSR_BIN_DIR) + "/hairsr"; }
fs::path data(const std::string& f) { return fs::path(HAIRSR_TEST_DATA) / f; }
fs::path exampleScene() { return fs::path(HAIRSR_SOURCE_DIR) / "examples/01_head_shake/scene.json"; }
fs::path sintelGroom() { return fs::path(HAIRSR_SOURCE_DIR) / "examples/02_sintel/sintel_hair.tfx"; }

class CliInputs : public ::testing::Test {
protected:
    void SetUp() override {
        mDir = fs::temp_directory_path() / ("hairsr_cli_inputs_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override {
        std::error_code ec;
        fs::permissions(mDir, fs::perms::owner_all, fs::perm_options::add, ec);
        fs::remove_all(mDir, ec);
    }
    /// Runs a shell command line under `timeout 120` (a hang fails the test: exit 124).
    Result run(const std::string& args) {
        const fs::path o = mDir / ".stdout", e = mDir / ".stderr";
        const std::string cmd = "timeout -k 5 120 " + args + " >" + q(o) + " 2>" + q(e) + " </dev/null";
        const int status = std::system(cmd.c_str());
        Result r;
        r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        r.out = slurp(o);
        r.err = slurp(e);
        fs::remove(o);
        fs::remove(e);
        return r;
    }
    /// Exit code 1, nothing on stdout, exactly one line on stderr: "hairsr: error: FILE: ...".
    void expectOneLineError(const Result& r, const fs::path& file, const std::string& says) {
        EXPECT_EQ(r.code, 1) << r.err;
        EXPECT_EQ(r.out, "");
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_EQ(r.err.rfind("hairsr: error: " + file.string() + ": ", 0), 0u) << r.err;
        EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
        EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
    }
    /// Names in mDir other than `keep`.
    std::vector<std::string> leftovers(const std::vector<std::string>& keep) const {
        std::vector<std::string> out;
        for (const auto& e : fs::directory_iterator(mDir)) {
            const std::string n = e.path().filename().string();
            if (std::find(keep.begin(), keep.end(), n) == keep.end()) out.push_back(n);
        }
        return out;
    }
    fs::path mDir;
};

TEST_F(CliInputs, CorruptedSintelCacheGivesOneError) {
    // The committed reproducer: sintel_hair.tfx converted, byte 1194 set to 0xf5. It crashed
    // libhdf5 (H5Literate freeing the link table it never filled).
    const fs::path fixture = data("alembic/sintel_corrupt_1194.abc");
    const fs::path bad = mDir / "bad.abc";
    fs::copy_file(fixture, bad);
    const uint64_t before = hashOf(bad);
    Result r = run(hairsr() + " info " + q(bad));
    expectOneLineError(r, bad, "damaged file");
    r = run(hairsr() + " info --json " + q(bad));
    EXPECT_EQ(r.code, 1);
    EXPECT_EQ(hashOf(bad), before);
    EXPECT_TRUE(leftovers({"bad.abc"}).empty());

    // The same made afresh with today's writer: never a crash, at most one error line.
    const fs::path tfx = sintelGroom();
    const uint64_t tfxHash = hashOf(tfx);
    const fs::path fresh = mDir / "fresh.abc";
    ASSERT_EQ(run(hairsr() + " convert " + q(tfx) + " -o " + q(fresh) + " -q").code, 0);
    {
        std::fstream f(fresh, std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(1194);
        f.put(char(0xf5));
    }
    r = run(hairsr() + " info " + q(fresh));
    EXPECT_TRUE(r.code == 0 || r.code == 1) << r.code << " " << r.err;
    if (r.code == 1) expectOneLineError(r, fresh, "");
    EXPECT_EQ(hashOf(tfx), tfxHash);
}

TEST_F(CliInputs, FileSizeLimitGivesOneErrorAndNoCrashAtExit) {
    // EFBIG from the kernel (RLIMIT_FSIZE, with SIGXFSZ ignored so that write() fails instead
    // of killing the process) at several points of the file. HDF5 1.10 crashed at exit
    // (H5_term_library) on the file whose close had failed.
    const fs::path tfx = sintelGroom();
    const uint64_t tfxHash = hashOf(tfx);
    for (int kb : {8, 64, 150}) {
        const fs::path out = mDir / "s.abc";
        Result r = run("bash -c \"trap '' XFSZ; ulimit -f " + std::to_string(kb) + "; exec " +
                       hairsr() + " convert " + q(tfx) + " -o " + q(out) + " -q\"");
        EXPECT_EQ(r.code, 1) << kb << " KiB: " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
        EXPECT_TRUE(leftovers({}).empty()) << kb << " KiB: " << leftovers({}).front();
    }
    EXPECT_EQ(hashOf(tfx), tfxHash);
}

TEST_F(CliInputs, FullTmpfsGivesOneErrorAndNoCrashAtExit) {
    // Issue 16's reproducer: a 2 MB tmpfs, in a private mount namespace (unshare -m) so that
    // nothing outside the test sees it. Needs root and mount namespaces: skipped elsewhere
    // (FileSizeLimitGivesOneErrorAndNoCrashAtExit covers the same path with EFBIG).
    if (::geteuid() != 0) GTEST_SKIP() << "needs root for a tmpfs";
    const fs::path mnt = mDir / "tmpfs";
    fs::create_directories(mnt);
    if (run("unshare -m sh -c " + q("mount -t tmpfs -o size=64k tmpfs " + mnt.string())).code != 0)
        GTEST_SKIP() << "mount namespaces are not available";
    const uint64_t sceneHash = hashOf(exampleScene());
    // `hairsr sim --guides` into 2 MB; the listing after it is written to a file (the tmpfs
    // vanishes with the namespace).
    const fs::path listing = mDir / "listing.txt";
    const std::string inner = "mount -t tmpfs -o size=2m tmpfs " + q(mnt) + " && " + hairsr() +
                              " sim " + q(exampleScene()) + " --guides -o " + q(mnt / "g.abc") +
                              " -q; rc=\\$?; ls -A " + q(mnt) + " > " + q(listing) + "; exit \\$rc";
    Result r = run("unshare -m sh -c \"" + inner + "\"");
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
    EXPECT_EQ(slurp(listing), "");  // no temporary file left on the full disk
    EXPECT_EQ(hashOf(exampleScene()), sceneHash);
}

/// Rewrites the uint32 words of attribute `attr` of `group` in an HDF5 file.
void setWords(const fs::path& file, const char* group, const char* attr, std::vector<uint32_t> w) {
    hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    hid_t g = H5Gopen2(f, group, H5P_DEFAULT);
    H5Adelete(g, attr);
    hsize_t n = w.size();
    hid_t s = H5Screate_simple(1, &n, nullptr);
    hid_t a = H5Acreate2(g, attr, H5T_STD_U32LE, s, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_UINT32, w.data());
    H5Aclose(a);
    H5Sclose(s);
    H5Gclose(g);
    H5Fclose(f);
}

TEST_F(CliInputs, SampleCountOf2To31IsRefusedQuickly) {
    const fs::path tfx = sintelGroom();
    const fs::path cache = mDir / "c.abc";
    ASSERT_EQ(run(hairsr() + " convert " + q(tfx) + " -o " + q(cache) + " -q").code, 0);
    const char* geom = "/ABC/hair/dense/.prop/.geom";
    // float32 x 3, array, with a time sampling: P.info = [w0, numSamples, timeSampling].
    const uint32_t w0 = 2u | (10u << 2) | (3u << 8) | 0x40u;
    // P alone claims 2^31-1 samples (the 1-frame cache stores one).
    fs::copy_file(cache, mDir / "p.abc");
    setWords(mDir / "p.abc", geom, "P.info", {w0, 0x7fffffffu, 1});
    Result r = run(hairsr() + " info " + q(mDir / "p.abc"));
    expectOneLineError(r, mDir / "p.abc", "2147483647");
    // P and .selfBnds and abc_max_samples all agree on 2^31-1 (a consistent static tail).
    fs::copy_file(cache, mDir / "all.abc");
    setWords(mDir / "all.abc", geom, "P.info", {w0, 0x7fffffffu, 1});
    setWords(mDir / "all.abc", geom, ".selfBnds.info", {1u | (11u << 2) | (6u << 8) | 0x40u, 0x7fffffffu, 1});
    r = run(hairsr() + " info " + q(mDir / "all.abc"));
    expectOneLineError(r, mDir / "all.abc", "2147483647 samples");
}

TEST_F(CliInputs, FifoSymlinkLoopAndUnreadableFileAreNamed) {
    const fs::path fifo = mDir / "pipe.abc";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
    expectOneLineError(run(hairsr() + " info " + q(fifo)), fifo, "FIFO");
    expectOneLineError(run(hairsr() + " info " + q(mDir / "pipe.json") + " --json"), mDir / "pipe.json",
                       "no such file");
    const fs::path fifoScene = mDir / "scene.json";
    ASSERT_EQ(::mkfifo(fifoScene.c_str(), 0644), 0);
    expectOneLineError(run(hairsr() + " info " + q(fifoScene)), fifoScene, "FIFO");
    expectOneLineError(run(hairsr() + " scene check " + q(fifoScene)), fifoScene, "FIFO");
    expectOneLineError(run(hairsr() + " convert " + q(fifo) + " -o " + q(mDir / "o.hair")), fifo, "FIFO");

    const fs::path a = mDir / "a.hair", b = mDir / "b.hair";
    fs::create_symlink(b, a);
    fs::create_symlink(a, b);
    expectOneLineError(run(hairsr() + " info " + q(a)), a, "symbolic links");

    const fs::path locked = mDir / "locked.hair";
    fs::copy_file(sintelGroom(), locked);
    ASSERT_EQ(::chmod(locked.c_str(), 0), 0);
    // root reads every file: take away the capabilities that let it (it keeps uid 0).
    const std::string asUser = ::geteuid() == 0 ? "setpriv --bounding-set -dac_override,-dac_read_search " : "";
    expectOneLineError(run(asUser + hairsr() + " info " + q(locked)), locked, "permission denied");
    EXPECT_EQ(leftovers({"pipe.abc", "scene.json", "a.hair", "b.hair", "locked.hair"}),
              std::vector<std::string>());
}

TEST_F(CliInputs, HostileScenesGiveShortErrorsNamingTheKey) {
    const fs::path fps = mDir / "fps.json";
    std::ofstream(fps) << R"({"hairsr_scene": 1, "frames": {"start": 1, "end": 2, "fps": 1e999}, "groom": {"file": "g.hair"}})";
    expectOneLineError(run(hairsr() + " info " + q(fps)), fps, "frames.fps: number overflow");
    expectOneLineError(run(hairsr() + " scene check " + q(fps)), fps, "frames.fps");

    // A 100 MB string value: refused by size, a short line.
    const fs::path big = mDir / "big.json";
    {
        std::ofstream o(big, std::ios::binary);
        o << R"({"hairsr_scene": 1, "groom": {"file": "g.hair", "format": ")";
        const std::string chunk(1 << 20, 'z');
        for (int i = 0; i < 100; ++i) o << chunk;
        o << R"("}})";
    }
    Result r = run(hairsr() + " info " + q(big));
    expectOneLineError(r, big, "too large for a scene file");
    EXPECT_LT(r.err.size(), 300u);
    // An 8 MB string value is parsed, and quoted short.
    const fs::path mid = mDir / "mid.json";
    std::ofstream(mid) << R"({"hairsr_scene": 1, "groom": {"file": "g.hair", "format": ")"
                       << std::string(8 << 20, 'z') << R"("}})";
    r = run(hairsr() + " info " + q(mid));
    expectOneLineError(r, mid, "groom.format");
    EXPECT_LT(r.err.size(), 400u);
}

TEST_F(CliInputs, SceneCheckRejectsWhatTheBakeWouldRejectBeforeAnyFrame) {
    // Three scenes that once passed `scene check` and then failed in the bake: a closed sphere
    // as the scalp, a groom of 1-point strands, a body mesh on which no scalp can be found.
    // Each must fail the check with one line, and the bake must fail the same way before it
    // writes anything.
    const fs::path example = fs::path(HAIRSR_SOURCE_DIR) / "examples/01_head_shake";
    const fs::path ball = mDir / "ball.obj";  // a closed octahedron, 0.1 m across
    std::ofstream(ball) << "v 0.05 0 0\nv -0.05 0 0\nv 0 0.05 0\nv 0 -0.05 0\nv 0 0 0.05\nv 0 0 -0.05\n"
                           "f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n";
    const fs::path dots = mDir / "dots.hair";  // cyHair: 50 strands of one point each
    {
        std::ofstream o(dots, std::ios::binary);
        const uint32_t strands = 50, points = 50, flags = 2 /*points*/, defaultSegments = 0;
        o.write("HAIR", 4);
        for (uint32_t v : {strands, points, flags, defaultSegments}) o.write(reinterpret_cast<const char*>(&v), 4);
        const float style[5] = {0.001f, 1, 0, 0, 0};
        o.write(reinterpret_cast<const char*>(style), sizeof style);
        o.write(std::string(88, '\0').data(), 88);
        for (uint32_t i = 0; i < points; ++i) {
            const float p[3] = {0.01f * float(i % 10), 0.1f, 0.01f * float(i / 10)};
            o.write(reinterpret_cast<const char*>(p), sizeof p);
        }
    }
    auto scene = [&](const std::string& name, const std::string& body) {
        const fs::path f = mDir / name;
        std::ofstream(f) << R"({"hairsr_scene": 1, "frames": {"start": 1, "end": 3, "fps": 24}, )" << body << "}";
        return f;
    };
    const std::vector<std::pair<fs::path, std::string>> cases = {
        {scene("sphere_scalp.json", R"("scalp": {"mesh": ")" + ball.string() + R"("}, "groom": {"file": ")" +
                                        (example / "groom.hair").string() + R"("})"),
         "scalp"},
        {scene("dots.json", R"("scalp": {"mesh": ")" + (example / "scalp.obj").string() +
                                R"("}, "groom": {"file": ")" + dots.string() + R"("})"),
         "point"},
        {scene("no_scalp.json", R"("groom": {"file": ")" + (example / "groom.hair").string() +
                                    R"("}, "colliders": [{"name": "body", "type": "mesh", "mesh": ")" +
                                    ball.string() + R"("}])"),
         "scalp"},
    };
    for (const auto& [file, says] : cases) {
        Result r = run(hairsr() + " scene check " + q(file) + " -q");
        EXPECT_EQ(r.code, 1) << file << ": " << r.err;
        EXPECT_EQ(r.out, "") << file;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << file << ": " << r.err;
        EXPECT_NE(r.err.find(says), std::string::npos) << file << ": " << r.err;
        EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
        const fs::path out = mDir / (file.stem().string() + ".abc");
        Result b = run(std::string(HAIRSR_BIN_DIR) + "/hairsr-bake " + q(file) + " -o " + q(out) + " -q");
        EXPECT_EQ(b.code, 1) << file << ": " << b.err;
        EXPECT_NE(b.err.find(says), std::string::npos) << file << ": " << b.err;
        EXPECT_FALSE(fs::exists(out)) << file;
    }
}

TEST_F(CliInputs, KilledRunsTemporaryIsCleanedByTheNextRun) {
    const fs::path out = mDir / "g.abc";
    const std::string cmd = hairsr() + " sim " + q(exampleScene()) + " --guides -o " + q(out) + " -q";
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), (char*)nullptr);
        ::_exit(127);
    }
    // Wait until the cache's temporary file exists (the simulation has started writing).
    fs::path temp;
    for (int i = 0; i < 1200 && temp.empty(); ++i) {
        for (const auto& e : fs::directory_iterator(mDir))
            if (e.path().filename().string().rfind(".g.abc.tmp-", 0) == 0) temp = e.path();
        if (temp.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_FALSE(temp.empty()) << "the run never created its temporary file";
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
    ASSERT_TRUE(fs::exists(temp));
    EXPECT_FALSE(fs::exists(out));
    // The next run for the same target removes it.
    Result r = run(hairsr() + " convert " + q(sintelGroom()) + " -o " + q(out) + " -q");
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_FALSE(fs::exists(temp));
    EXPECT_EQ(leftovers({"g.abc"}), std::vector<std::string>());
}

}  // namespace
