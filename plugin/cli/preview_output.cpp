// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/cli/preview_output.h"

#include "core/base/error.h"

namespace hairsr::cli {

void writePreview(const std::filesystem::path&, const std::filesystem::path& png, const SceneData&, int, int) {
    throw Error(png.string() + ": preview rendering is not available in this build yet");
}

}  // namespace hairsr::cli
