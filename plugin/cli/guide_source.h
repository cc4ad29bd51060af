// SPDX-License-Identifier: GPL-3.0-or-later
// Reading simulated guide frames from a guide cache and checking that they are the guides the
// scene's groom set-up expects.
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include "core/pipeline/groom_setup.h"
#include "io/alembic/curve_cache.h"

namespace hairsr::cli {

class GuideCache {
public:
    /// Opens `path` and checks it holds `expected` guides of the expected sample count
    /// (ValueError naming the file, and what differs, otherwise).
    GuideCache(const std::filesystem::path& path, const GroomSetup& groom);
    int firstFrame() const { return mReader->info().firstFrame; }
    int lastFrame() const { return firstFrame() + mReader->info().frames - 1; }
    /// Guide positions of scene frame `frame` (ValueError when the cache does not hold it).
    void read(int frame, std::vector<Vec3f>& out) const;
    const CurveCacheInfo& info() const { return mReader->info(); }

private:
    std::filesystem::path mPath;
    std::unique_ptr<CurveCacheReader> mReader;
};

}  // namespace hairsr::cli
