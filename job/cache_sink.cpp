// SPDX-License-Identifier: GPL-3.0-or-later
#include "job/cache_sink.h"

#include "core/base/error.h"

namespace hairsr {

CacheSink::CacheSink(std::filesystem::path output, CurveCacheOptions options)
    : mOutput(std::move(output)), mOptions(std::move(options)) {}

CacheSink::~CacheSink() = default;

void CacheSink::begin(const BakeLayout& layout) {
    CurveCacheOptions o = mOptions;
    o.fps = layout.fps;
    o.firstFrame = layout.frames.first;
    // The cache conventions of docs/formats.md: units, root uv, ids.
    o.metresPerUnit = layout.metresPerUnit;
    o.velocitiesGiven = true;  // the bake writes its own (FrameSink::write())
    o.rootUVs = layout.rootUVs;
    o.guideIds = layout.guideIds;
    o.strandIds.resize(layout.curvePoints.size());
    for (size_t s = 0; s < o.strandIds.size(); ++s) o.strandIds[s] = int32_t(s);
    mWriter = std::make_unique<CurveCacheWriter>(mOutput, layout.curvePoints, layout.widths, o);
}

void CacheSink::write(int frame, const std::vector<Vec3f>& positions, const std::vector<Vec3f>& velocities) {
    if (!mWriter) throw ValueError("cache sink: write() before begin()");
    if (velocities.size() != positions.size())
        throw ValueError("cache sink: frame " + std::to_string(frame) + ": " + std::to_string(velocities.size()) +
                         " velocities for " + std::to_string(positions.size()) + " points");
    mWriter->writeFrame(positions.data(), velocities.data());
}

void CacheSink::finish() {
    if (!mWriter) throw ValueError("cache sink: finish() before begin()");
    mWriter->finish();
}

}  // namespace hairsr
