// SPDX-License-Identifier: GPL-3.0-or-later
// The usual FrameSink: an animated curve cache (io/alembic/curve_cache.h) written under a
// temporary name and renamed when the job's run succeeded; on an error or a cancel the
// temporary file is removed, so a failed bake never leaves a cache behind.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "io/alembic/curve_cache.h"
#include "job/bake_job.h"

namespace hairsr {

class CacheSink : public FrameSink {
public:
    /// `options`: fps, first frame, metres per unit, root uv, strand and guide ids are taken
    /// from the job's layout; the rest (format, names, description) as given.
    explicit CacheSink(std::filesystem::path output, CurveCacheOptions options = {});
    ~CacheSink() override;

    void begin(const BakeLayout& layout) override;
    void write(int frame, const std::vector<Vec3f>& positions, const std::vector<Vec3f>& velocities) override;
    void finish() override;

    const std::filesystem::path& output() const { return mOutput; }

private:
    std::filesystem::path mOutput;
    CurveCacheOptions mOptions;
    std::unique_ptr<CurveCacheWriter> mWriter;
};

}  // namespace hairsr
