// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/cli/sr_bridge.h"

#include <memory>

#include "core/base/error.h"
#include "core/learn/sr_features.h"
#include "core/sr/sr_model.h"

namespace hairsr::cli {

namespace fs = std::filesystem;

std::vector<fs::path> defaultModelCandidates() {
    std::vector<fs::path> c;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec && !exe.empty()) {
        c.push_back(exe.parent_path().parent_path().parent_path() / "models" / "default.hsrm");
        c.push_back(exe.parent_path().parent_path() / "models" / "default.hsrm");
    }
    c.push_back(fs::path(HAIRSR_SOURCE_DIR) / "models" / "default.hsrm");
    return c;
}

fs::path defaultModelPath() {
    const std::vector<fs::path> c = defaultModelCandidates();
    for (const fs::path& p : c) {
        std::error_code ec;
        if (fs::is_regular_file(p, ec)) return p;
    }
    return c.front();
}

SuperResolve makeSuperResolve(const fs::path& model, const Upres& upres, int threads) {
    fs::path file = model;
    if (file.empty()) {
        file = defaultModelPath();
        std::error_code ec;
        if (!fs::is_regular_file(file, ec)) {
            std::string where;
            for (const fs::path& p : defaultModelCandidates()) where += (where.empty() ? "" : ", ") + p.string();
            throw ModelError("method sr: no model given and the shipped default model is not installed (looked in " +
                             where + "); pass --model or set \"upres\": {\"model\": ...}");
        }
    }
    auto m = std::make_shared<SrModel>(SrModel::load(file));
    try {
        return makeSrStage(m, upres, threads);
    } catch (const ModelError& e) {
        throw ModelError(file.string() + ": " + e.what());
    }
}

}  // namespace hairsr::cli
