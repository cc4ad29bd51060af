// SPDX-License-Identifier: GPL-3.0-or-later
// Animated linear-curve caches in Alembic's HDF5 layout (AbcCoreHDF5, file version -8), written
// and read with plain libhdf5; the layout is described in docs/alembic-hdf5.md (shared docs).
// The writer streams frame by frame with memory bounded by one frame; the reader opens caches
// written by it or by the Alembic library itself (HDF5 back end only, not Ogawa).
//
// HDF5 is not used from several threads at once by this module: use one writer or reader per
// thread at a time (the HDF5 library serialises calls anyway).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/base/vec.h"
#include "core/strand/strand_set.h"

namespace hairsr {

struct CurveCacheOptions {
    double fps = 24.0;              ///< uniform time sampling, samples per second (> 0)
    int firstFrame = 1;             ///< sample j is at time (firstFrame + j) / fps seconds
    std::string application = "hairsr";  ///< archive `_ai_Application` (no ';' or '=')
    std::string description;        ///< archive `_ai_Description` (may be empty: not written)
    std::string xformName = "hair"; ///< the xform object under the archive top
    std::string curvesName = "dense";  ///< the curves object inside the xform
    /// Archive `_ai_DateWritten`. Empty: the current local time in ctime() form
    /// ("Mon Dec 14 16:31:02 2026"). Set it for byte-reproducible caches.
    std::string dateWritten;
    /// Exact time sampling, seconds: the time between samples and the time of sample 0, as
    /// another cache stores them (CurveCacheInfo::fps and startTime), so that a cache copied
    /// or merged from it holds the same bits (1 / (1 / fps) is not always fps, e.g. 29.97).
    /// Both 0: `1 / fps` and `firstFrame / fps`.
    double timePerSample = 0, startTime = 0;
};

/// Streams an animated linear-curve cache frame by frame; memory bounded by one frame.
/// Writes to a temporary file (core/base/atomic_file.h) renamed onto `path` by finish();
/// destroying it without finish() removes the temporary file.
///
/// Layout: /ABC/<xformName> (identity Xform) / <curvesName> (Curves: P animated, nVertices and
/// curveBasisAndType constant, width constant, .velocities, .selfBnds per sample), uniform
/// time sampling 1 at `fps`, repeats and identical samples stored as HDF5 hard links exactly
/// as Alembic does it.
class CurveCacheWriter {
public:
    /// `nVertices` [curves] point count of each curve (each >= 1); `widths` [points] scene
    /// units (diameter) or empty for no width property. Throws ValueError for bad counts,
    /// widths or options, IoError when the file cannot be created.
    CurveCacheWriter(const std::filesystem::path& path, std::vector<int32_t> nVertices,
                     std::vector<float> widths, CurveCacheOptions options = {});
    CurveCacheWriter(const CurveCacheWriter&) = delete;
    CurveCacheWriter& operator=(const CurveCacheWriter&) = delete;
    ~CurveCacheWriter();

    /// Appends one sample. `positions` [points] scene units; `velocities` [points] units/s,
    /// or nullptr: backward difference against the previous frame times fps (zero on the
    /// first frame). Throws ValueError naming frame, strand and point for NaN/Inf, IoError
    /// when HDF5 fails to write.
    void writeFrame(const Vec3f* positions, const Vec3f* velocities = nullptr);
    /// Writes the property infos and `abc_max_samples`, closes the HDF5 file and renames it
    /// onto the target. Throws ValueError when no frame was written.
    void finish();
    int framesWritten() const;

    size_t curveCount() const;
    size_t pointCount() const;
    /// Bytes the writer holds in per-point buffers (previous frame, scratch velocities).
    /// Constant after the first frames: it never grows with the number of frames.
    size_t bufferedBytes() const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

struct CurveCacheInfo {
    std::string application, description, curvesPath /* e.g. "/hair/dense" */;
    int frames = 0;          ///< samples of P
    double fps = 24;         ///< samples per second (1 / time per sample)
    double startTime = 0;    ///< time of sample 0, seconds
    double timePerSample = 1.0 / 24;  ///< seconds between samples, as stored (fps = 1 / it)
    int firstFrame = 1;      ///< round(startTime * fps)
    std::vector<int32_t> nVertices;   ///< [curves]
    bool hasWidths = false, hasVelocities = false;
    int curveType = 1 /*0 cubic, 1 linear, 2 variable order*/;
    int wrap = 0;            ///< 0 non-periodic, 1 periodic
    int basis = 0;           ///< 0 none, 1 bezier, 2 bspline, 3 catmullrom, 4 hermite, 5 power
    std::string widthScope;  ///< width geoScope ("vtx", "con", "uni", ...); empty: no widths
    int timeSamplings = 0;   ///< stored time samplings (not counting the identity one)
    std::vector<int64_t> maxSamples;  ///< abc_max_samples, one per time sampling (may be empty)
    size_t pointCount() const;
};

/// Reads a cache written by CurveCacheWriter or by Alembic itself (HDF5 back end): finds the
/// first curves object in the hierarchy. Throws FormatError naming the file and what is wrong
/// (also for Ogawa files: say that only the HDF5 back end is supported), IoError when the file
/// cannot be opened at all.
class CurveCacheReader {
public:
    explicit CurveCacheReader(const std::filesystem::path& path);
    CurveCacheReader(const CurveCacheReader&) = delete;
    CurveCacheReader& operator=(const CurveCacheReader&) = delete;
    ~CurveCacheReader();

    const CurveCacheInfo& info() const;
    /// Time of `sample` in seconds.
    double sampleTime(int sample) const;
    /// `out` [points] scene units. Throws ValueError for a sample outside [0, frames).
    void readPositions(int sample, std::vector<Vec3f>& out) const;
    /// `out` [points] units/s; zeros when the cache has no velocities.
    void readVelocities(int sample, std::vector<Vec3f>& out) const;
    /// Sample 0 of the width property as stored ([points] for vtx scope), empty when absent.
    std::vector<float> widths() const;
    /// The stored `.selfBnds` of `sample`.
    Box3d bounds(int sample) const;
    /// Offsets from nVertices, positions and widths (expanded to [points] for constant or
    /// per-curve scope).
    StrandSet frame(int sample) const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

/// MurmurHash3_x64_128, seed 0, as Alembic uses it for sample keys: out[0] = h1, out[1] = h2
/// (stored in the `key` attribute as two little-endian uint64).
void murmur3x64_128(const void* data, size_t bytes, uint64_t out[2]);

}  // namespace hairsr
