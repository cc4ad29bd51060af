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
    mWriter = std::make_unique<CurveCacheWriter>(mOutput, layout.curvePoints, layout.widths, o);
}

void CacheSink::write(int frame, const std::vector<Vec3f>& positions, const std::vector<Vec3f>& velocities) {
    if (!mWriter) throw ValueError("cache sink: write() before begin()");
    mWriter->writeFrame(positions.data(), velocities.empty() ? nullptr : velocities.data());
}

void CacheSink::finish() {
    if (!mWriter) throw ValueError("cache sink: finish() before begin()");
    mWriter->finish();
}

}  // namespace hairsr
