// SPDX-License-Identifier: GPL-3.0-or-later
// Animated linear-curve caches in Alembic's layout, written and read without the Alembic
// library: the HDF5 back end (AbcCoreHDF5, file version -8, through plain libhdf5; the
// default) and the Ogawa back end (AbcCoreOgawa, hairsr's own small codec). The layouts and
// hairsr's conventions (units, uv, ids, widths) are described in docs/formats.md.
// The writer streams frame by frame with memory bounded by one frame; the reader opens caches
// written by it or by the Alembic library itself, telling the back ends apart by their magic
// bytes.
//
// HDF5 is not used from several threads at once by this module: use one writer or reader per
// thread at a time (the HDF5 library serialises calls anyway).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/base/enum_names.h"
#include "core/base/vec.h"
#include "core/strand/strand_set.h"

namespace hairsr {

/// Alembic's two back ends.
enum class CacheFormat {
    Hdf5,   ///< AbcCoreHDF5 (the default everywhere)
    Ogawa,  ///< AbcCoreOgawa (what DCCs write and what Blender and Unreal read)
};
inline constexpr EnumName<CacheFormat> kCacheFormatNames[] = {
    {CacheFormat::Hdf5, "hdf5", "Alembic's HDF5 back end (the default)"},
    {CacheFormat::Ogawa, "ogawa", "Alembic's Ogawa back end (what official Blender, Maya, Houdini and Unreal read)"},
};
/// "hdf5" or "ogawa" (case-insensitive). Throws ValueError naming the valid names.
CacheFormat parseCacheFormat(const std::string& name);
/// "hdf5" or "ogawa".
const char* cacheFormatName(CacheFormat format);
/// The back end of an existing file by its magic bytes (the HDF5 signature or "Ogawa").
/// Throws IoError when the file cannot be read, FormatError when it is neither.
CacheFormat detectCacheFormat(const std::filesystem::path& path);

/// One value (`extent` values) per curve, written as an arbitrary geometry parameter
/// `.geom/.arbGeomParams/<name>` with uniform (per-curve) scope, constant over time. Exactly
/// one of `ints` / `floats` holds [curves x extent] values. The reader returns attributes of
/// any scope it can read (con: 1 element, uni: [curves], vtx/var: [points]).
struct CurveAttribute {
    std::string name;             ///< no '/', not empty; "strand_id" / "guide_id" are reserved
    std::string scope = "uni";    ///< geoScope: "con", "uni", "var", "vtx" or "fvr"
    int extent = 1;               ///< values per element, 1..4
    bool isInt = false;           ///< int32 values in `ints`, else float32 in `floats`
    std::vector<int32_t> ints;    ///< [elements x extent]
    std::vector<float> floats;    ///< [elements x extent]
    size_t elements() const {
        const size_t n = isInt ? ints.size() : floats.size();
        return extent > 0 ? n / size_t(extent) : 0;
    }
};

/// Metres in one scene unit (1 = metres, 0.01 = centimetres) when nothing says otherwise.
constexpr double kDefaultMetresPerUnit = 1.0;
/// Strand diameter written when a groom has no widths: 80 micrometres (a typical human hair),
/// converted to scene units with CurveCacheOptions::metresPerUnit.
constexpr double kDefaultHairWidthMetres = 80e-6;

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

    /// The back end to write. HDF5 is the default; Ogawa is for DCCs that read only Ogawa.
    CacheFormat format = CacheFormat::Hdf5;
    /// Large writes (the samples of a dense frame) go around the page cache (O_DIRECT) where
    /// the file system allows it, and through it where not. The kernel's copy into the page
    /// cache costs CPU that the frame loop needs. The file is the same either way (the same
    /// bytes but for the modification times HDF5 stamps into its object headers). false:
    /// every write through the page cache (a file read back at once is then still in memory).
    bool bypassPageCache = true;
    /// Every writeFrame() passes velocities (a bake computes them): the writer then keeps no copy
    /// of the previous frame for a backward difference (tens of megabytes, copied every frame),
    /// and a frame without velocities is a ValueError.
    bool velocitiesGiven = false;
    /// Scene units, metres per unit (> 0, finite): recorded as archive metadata
    /// `hairsr_metres_per_unit` and as the user property `.geom/.userProperties/
    /// metres_per_unit` (float64) of the curves.
    double metresPerUnit = kDefaultMetresPerUnit;
    /// Width (diameter, scene units) of every point when the writer is given no widths.
    /// <= 0: kDefaultHairWidthMetres / metresPerUnit. Widths are always written.
    double defaultWidth = 0;
    /// [curves] root UV of each curve on the scalp chart, written as the curves' `uv`
    /// (float2, uniform scope, constant); empty: no `uv`.
    std::vector<Vec2f> rootUVs;
    /// [curves] written as `.arbGeomParams/strand_id` (int32, uniform); empty: not written.
    std::vector<int32_t> strandIds;
    /// [curves] guide driving each curve, -1 for none: `.arbGeomParams/guide_id`; empty:
    /// not written.
    std::vector<int32_t> guideIds;
    /// More per-curve attributes (clump or guide weights, ...), each [curves x extent];
    /// written as `.arbGeomParams/<name>` with uniform scope. `scope` must be "uni".
    std::vector<CurveAttribute> attributes;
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
/// Layout (either back end): /ABC/<xformName> (identity Xform) / <curvesName> (Curves: P
/// animated; nVertices, curveBasisAndType, width, uv and .arbGeomParams constant;
/// .velocities and .selfBnds per sample; .userProperties/metres_per_unit), uniform time
/// sampling 1 at `fps`; repeats and identical samples share storage exactly as Alembic does
/// it (HDF5 hard links, shared Ogawa data blocks).
class CurveCacheWriter {
public:
    /// `nVertices` [curves] point count of each curve (each >= 1); `widths` [points] scene
    /// units (diameter), or empty for options.defaultWidth at every point. Throws ValueError
    /// for bad counts, widths or options (naming the option), IoError when the file cannot
    /// be created.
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
    /// Writes the headers (HDF5: property infos and `abc_max_samples`), closes the file and
    /// renames it onto the target. Throws ValueError when no frame was written.
    void finish();
    int framesWritten() const;

    size_t curveCount() const;
    size_t pointCount() const;
    /// Bytes the writer holds in per-point buffers (previous frame, scratch velocities).
    /// Constant after the first frames: it never grows with the number of frames.
    size_t bufferedBytes() const;
    CacheFormat format() const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

/// An arbitrary geometry parameter the reader found (`.geom/.arbGeomParams/<name>`).
struct CurveAttributeInfo {
    std::string name;
    std::string scope;   ///< geoScope ("con", "uni", "var", "vtx", "fvr"; "con" when unset)
    std::string pod;     ///< "int32", "float32", ... (only int32 and float32 are readable)
    int extent = 1;
    bool indexed = false;  ///< an indexed parameter (.vals + .indices): listed, not read
};

struct CurveCacheInfo {
    std::string application, description, curvesPath /* e.g. "/hair/dense" */;
    CacheFormat format = CacheFormat::Hdf5;  ///< the back end of the file
    std::string alembicVersion;  ///< archive `_ai_AlembicVersion` ("" when absent)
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
    /// Metres per scene unit as recorded (the curves' `.userProperties/metres_per_unit`, else
    /// the archive's `hairsr_metres_per_unit`); 0 when the file does not say.
    double metresPerUnit = 0;
    std::string uvScope;     ///< `uv` geoScope ("uni": one per curve); empty: no readable uv
    std::vector<CurveAttributeInfo> attributes;  ///< .arbGeomParams, in file order
    int timeSamplings = 0;   ///< stored time samplings (not counting the identity one)
    std::vector<int64_t> maxSamples;  ///< abc_max_samples, one per time sampling (may be empty)
    size_t pointCount() const;
    /// The attribute named `name`, or nullptr.
    const CurveAttributeInfo* attribute(const std::string& name) const;
};

/// Reads a cache written by CurveCacheWriter or by Alembic itself, HDF5 or Ogawa (told apart
/// by the magic bytes, not the extension): finds the first curves object in the hierarchy.
/// Throws FormatError naming the file and what is wrong (also for curves hairsr cannot read
/// as polylines: cubic, variable-order or periodic ones, naming the object), IoError when the
/// file cannot be opened at all (missing, not a regular file).
class CurveCacheReader {
public:
    explicit CurveCacheReader(const std::filesystem::path& path);
    CurveCacheReader(const CurveCacheReader&) = delete;
    CurveCacheReader& operator=(const CurveCacheReader&) = delete;
    ~CurveCacheReader();

    const CurveCacheInfo& info() const;
    /// The file this reader reads (for messages).
    std::string fileName() const;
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
    /// [curves] `uv` per curve (from a per-vertex `uv`: each curve's root point); empty
    /// when the cache has none.
    std::vector<Vec2f> rootUVs() const;
    /// Sample 0 of `.arbGeomParams/<name>` (hairsr writes them constant). Throws ValueError
    /// when there is no such attribute, FormatError when it is not int32 or float32, indexed,
    /// or its count does not fit its scope.
    CurveAttribute attribute(const std::string& name) const;
    /// [curves] `strand_id` / `guide_id` when the cache has them with uniform scope, else empty.
    std::vector<int32_t> strandIds() const;
    std::vector<int32_t> guideIds() const;
    /// Offsets from nVertices, positions and widths (expanded to [points] for constant or
    /// per-curve scope), rootUVs from `uv` and guideIds from `guide_id` when present.
    StrandSet frame(int sample) const;

    /// Reads an Ogawa archive held in memory (`name` for messages): the fuzz harness's door.
    static std::unique_ptr<CurveCacheReader> fromOgawaBytes(const std::string& name,
                                                            std::vector<uint8_t> bytes);

private:
    struct Impl;
    class OgawaCurves;
    CurveCacheReader();
    std::unique_ptr<Impl> mImpl;             // HDF5
    std::unique_ptr<OgawaCurves> mOgawa;     // Ogawa (then mImpl is unused)
};

class Progress;

/// What copyCurveCache() changes. Each field at its default keeps what the input says.
struct CurveCacheCopyOptions {
    CacheFormat format = CacheFormat::Hdf5;  ///< the output's back end
    /// Multiplies positions, velocities, widths and bounds (file units to new units); the
    /// recorded metres per unit is divided by it, so the hair keeps its size in metres.
    double unitScale = 1.0;
    /// > 0: the output's samples per second. The same samples are retimed, so stored
    /// velocities (units/s) are multiplied by fps / the input's fps. 0: keep the input's.
    double fps = 0;
    /// The output's first frame. Unset: the input's (with `frame`: the frame of that sample).
    std::optional<int> firstFrame;
    /// >= 0: only this sample, as the output's single sample.
    int frame = -1;
    /// >= 2: resample every curve to this many points by arc length in every frame (widths
    /// and velocities interpolated at the same places); 0 keeps the curves' points.
    uint32_t samples = 0;
    /// > 0: the output's metres per unit, recorded as given. 0: the input's recorded value
    /// (kDefaultMetresPerUnit when it records none) divided by unitScale.
    double metresPerUnit = 0;
    std::string description;  ///< archive `_ai_Description`; empty: the input's
    std::string application = "hairsr";
};

/// Fills the static data and metadata of `reader`'s cache into writer options: back end,
/// application, description, metres per unit, object names, root `uv`, strand and guide ids
/// and the per-curve attributes (those the writer cannot write, not per-curve int32/float32,
/// are left out and reported through `progress->warn`). What a copy and a merge keep.
void staticCacheOptions(const CurveCacheReader& reader, CurveCacheOptions& options, Progress* progress = nullptr);

/// Copies an animated curve cache (either back end) into a new cache frame by frame (memory
/// bounded by about three frames), applying `options`; keeps the object names (the curves'
/// parent and name: `/hair/guides` stays `/hair/guides`), widths, `uv`, ids and per-curve
/// attributes. Per-point attributes of other scopes cannot be written and are left out
/// (reported through `progress->warn`). Returns the number of frames written. Throws what the
/// reader and writer throw, ValueError for bad options, Cancelled through `progress`.
int copyCurveCache(const std::filesystem::path& in, const std::filesystem::path& out,
                   const CurveCacheCopyOptions& options, Progress* progress = nullptr);

/// MurmurHash3_x64_128, seed 0, as Alembic uses it for sample keys: out[0] = h1, out[1] = h2
/// (stored in the `key` attribute as two little-endian uint64).
void murmur3x64_128(const void* data, size_t bytes, uint64_t out[2]);

}  // namespace hairsr
