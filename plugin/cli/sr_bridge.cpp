// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/cli/sr_bridge.h"

#include "core/base/error.h"

namespace hairsr::cli {

std::filesystem::path defaultModelPath() {
    return std::filesystem::path(HAIRSR_SOURCE_DIR) / "models" / "default";
}

SuperResolve makeSuperResolve(const std::filesystem::path& model, const Upres&) {
    throw ModelError("method sr: no super-resolution model is available in this build yet (" +
                     (model.empty() ? defaultModelPath() : model).string() + ")");
}

}  // namespace hairsr::cli
