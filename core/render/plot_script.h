// SPDX-License-Identifier: GPL-3.0-or-later
// Plots through matplotlib: hairsr writes a CSV and one of the scripts in scripts/ (e.g.
// scripts/plot_bench.py CSV -o PNG) draws it, with Debian's Python and python3-matplotlib
// when they are installed. Without them nothing is drawn and the caller tells the user the
// command that would (the CSV is the record; the picture is a view of it).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace hairsr {

/// What runPlotScript did.
struct PlotScriptRun {
    bool drawn = false;   ///< the script ran and exited 0
    std::string python;   ///< the interpreter used; "" when none with matplotlib was found
    /// The command line that draws the picture (to print when nothing was drawn), e.g.
    /// "python3 scripts/plot_bench.py bench.csv -o bench.png".
    std::string command;
    /// Why nothing was drawn, in one line, with what to install; "" when drawn.
    std::string reason;
};

/// The Python interpreter that can import matplotlib: the environment variable
/// HAIRSR_PLOT_PYTHON when it is set (an empty value or "none": no interpreter), else
/// /usr/bin/python3 (Debian's, where python3-matplotlib installs), else `python3` on PATH.
/// Each candidate is tried with `-c "import matplotlib"`. "" when none works.
std::string findPlotPython();

/// scripts/`name` of this hairsr: beside the running executable (EXE/../../scripts, as in
/// build/bin/hairsr of a checkout, and EXE/../share/hairsr/scripts) or in the source tree this
/// binary was built from. Empty when not found.
std::filesystem::path findPlotScript(const std::string& name);

/// Runs scripts/`script` with `args` under findPlotPython() and waits (its stdout is
/// discarded, its stderr kept in a temporary file for the error message). Throws IoError when the script cannot be
/// found, or when it runs and fails (the message quotes the last line it printed: a CSV that
/// hairsr wrote and its own script refuses is a bug worth reporting). No interpreter with
/// matplotlib is not an error: `drawn` is false and `reason` says what to install.
PlotScriptRun runPlotScript(const std::string& script, const std::vector<std::string>& args);

}  // namespace hairsr
