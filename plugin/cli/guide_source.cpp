// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/cli/guide_source.h"

#include "core/base/error.h"

namespace hairsr::cli {

GuideCache::GuideCache(const std::filesystem::path& path, const GroomSetup& groom)
    : mPath(path), mReader(std::make_unique<CurveCacheReader>(path)) {
    const CurveCacheInfo& info = mReader->info();
    const size_t want = groom.guides.strandCount();
    if (info.nVertices.size() != want)
        throw ValueError(path.string() + ": holds " + std::to_string(info.nVertices.size()) +
                         " curves, but the scene's groom set-up has " + std::to_string(want) +
                         " guides (was it made with `hairsr sim --guides` from this scene?)");
    for (size_t s = 0; s < want; ++s)
        if (uint32_t(info.nVertices[s]) != groom.guides.pointsOf(s))
            throw ValueError(path.string() + ": guide " + std::to_string(s) + " has " +
                             std::to_string(info.nVertices[s]) + " points, the scene's guides have " +
                             std::to_string(groom.guides.pointsOf(s)));
    if (info.frames < 1) throw ValueError(path.string() + ": the guide cache has no frames");
}

void GuideCache::read(int frame, std::vector<Vec3f>& out) const {
    const int i = frame - firstFrame();
    if (i < 0 || i >= mReader->info().frames)
        throw ValueError(mPath.string() + ": frame " + std::to_string(frame) + " is not in the guide cache (frames " +
                         std::to_string(firstFrame()) + "-" + std::to_string(lastFrame()) + ")");
    mReader->readPositions(i, out);
    for (size_t p = 0; p < out.size(); ++p)
        if (!isFinite(out[p]))
            throw ValueError(mPath.string() + ": frame " + std::to_string(frame) + ", point " + std::to_string(p) +
                             ": guide position is not finite");
}

}  // namespace hairsr::cli
