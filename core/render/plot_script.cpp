// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/render/plot_script.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <system_error>

#include "core/base/error.h"

#ifndef HAIRSR_SOURCE_DIR
#define HAIRSR_SOURCE_DIR ""
#endif

namespace hairsr {

namespace fs = std::filesystem;

namespace {

// Runs argv (argv[0] looked up on PATH when it has no '/'), stdout to /dev/null and stderr to
// `errLog` (or /dev/null); returns the exit status (127: could not run, 128 + N: signal N).
int runQuiet(const std::vector<std::string>& args, const std::string& errLog) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const pid_t pid = fork();
    if (pid < 0) return 127;
    if (pid == 0) {
        const int out = ::open("/dev/null", O_WRONLY);
        const int err = errLog.empty() ? out : ::open(errLog.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
        const int in = ::open("/dev/null", O_RDONLY);
        if (in >= 0) dup2(in, 0);
        if (out >= 0) dup2(out, 1);
        if (err >= 0) dup2(err, 2);
        execvp(argv[0], argv.data());
        _exit(127);
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) return 127;
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

bool importsMatplotlib(const std::string& python) {
    return runQuiet({python, "-c", "import matplotlib"}, "") == 0;
}

std::string lastLineOf(const std::string& file) {
    std::ifstream in(file);
    std::string line, last;
    while (std::getline(in, line))
        if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
    return last;
}

// Quotes an argument for a command line shown to people (POSIX shell single quotes).
std::string shellQuote(const std::string& s) {
    if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-+=./,:@") ==
                          std::string::npos)
        return s;
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

}  // namespace

std::string findPlotPython() {
    if (const char* env = std::getenv("HAIRSR_PLOT_PYTHON")) {
        const std::string p = env;
        if (p.empty() || p == "none") return "";
        return importsMatplotlib(p) ? p : "";
    }
    std::error_code ec;
    if (fs::exists("/usr/bin/python3", ec) && importsMatplotlib("/usr/bin/python3")) return "/usr/bin/python3";
    if (importsMatplotlib("python3")) return "python3";
    return "";
}

fs::path findPlotScript(const std::string& name) {
    std::vector<fs::path> candidates;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec && !exe.empty()) {
        candidates.push_back(exe.parent_path().parent_path().parent_path() / "scripts" / name);
        candidates.push_back(exe.parent_path().parent_path() / "share" / "hairsr" / "scripts" / name);
    }
    if (std::string(HAIRSR_SOURCE_DIR).size() > 0) candidates.push_back(fs::path(HAIRSR_SOURCE_DIR) / "scripts" / name);
    for (const fs::path& p : candidates)
        if (fs::is_regular_file(p, ec)) return p;
    return {};
}

PlotScriptRun runPlotScript(const std::string& script, const std::vector<std::string>& args) {
    PlotScriptRun r;
    const fs::path file = findPlotScript(script);
    if (file.empty()) throw IoError("plot: scripts/" + script + " not found beside this hairsr or in its source tree");
    r.command = "python3 " + shellQuote(file.string());
    for (const auto& a : args) r.command += " " + shellQuote(a);
    r.python = findPlotPython();
    if (r.python.empty()) {
        r.reason = "no Python 3 with matplotlib (Debian: apt-get install python3-matplotlib)";
        return r;
    }
    std::vector<std::string> argv{r.python, file.string()};
    argv.insert(argv.end(), args.begin(), args.end());
    std::error_code ec;
    fs::path errLog = fs::temp_directory_path(ec);
    if (ec) errLog = "/tmp";
    errLog /= "hairsr-plot-" + std::to_string(getpid()) + ".log";
    const int rc = runQuiet(argv, errLog.string());
    const std::string last = lastLineOf(errLog.string());
    fs::remove(errLog, ec);
    if (rc != 0)
        throw IoError("plot: " + r.command + " failed (exit " + std::to_string(rc) + ")" +
                      (last.empty() ? std::string() : ": " + last));
    r.drawn = true;
    return r;
}

}  // namespace hairsr
