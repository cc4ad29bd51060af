// SPDX-License-Identifier: GPL-3.0-or-later
// What the HDF5 and Ogawa halves of the curve cache share: hairsr's property and metadata
// names (docs/formats.md), the `_ai_AlembicVersion` text, the check that refuses curves
// hairsr cannot read as polylines, and the assembly of a StrandSet from a sample. Private
// to io/alembic.
#pragma once

#include <string>
#include <vector>

#include "io/alembic/curve_cache.h"

namespace hairsr::abc {

/// Archive metadata key holding CurveCacheOptions::metresPerUnit.
constexpr const char* kUnitsMetaKey = "hairsr_metres_per_unit";
/// Archive metadata key holding the hairsr version that wrote the file.
constexpr const char* kVersionMetaKey = "hairsr_version";
/// The curves' user property (`.geom/.userProperties/<this>`, float64 scalar).
constexpr const char* kUnitsUserProperty = "metres_per_unit";
constexpr const char* kStrandIdName = "strand_id";
constexpr const char* kGuideIdName = "guide_id";

/// Alembic's library version whose layouts the writers follow (1.8.12), as
/// `abc_release_version` / the Ogawa library-version word.
constexpr int kAlembicReleaseVersion = 10812;
/// `_ai_AlembicVersion` in the form Alembic writes it: "Alembic 1.8.12 (built Mmm dd yyyy
/// hh:mm:ss)", with the build date and time of this library.
std::string alembicVersionString();

/// Refuses (FormatError naming `file` and the curves object `path`) what would be misread as
/// open polylines: cubic or variable-order curves, and periodic (closed) ones. Linear curves
/// pass whatever basis byte they store (the basis does not apply to them).
void checkLinearCurves(const std::string& file, const std::string& path, int type, int wrap,
                       int basis);

/// Parses a metres-per-unit value from metadata text; 0 when absent or not a finite value > 0.
double parseMetresPerUnit(const std::string& text);

/// Builds frame(): offsets from `info.nVertices`, the given positions [points], widths (any of
/// [points], [curves] or 1 value; expanded to [points]), root UVs [curves] and guide ids
/// [curves] (each may be empty). Throws FormatError naming `file` for counts that fit nothing.
StrandSet assembleFrame(const std::string& file, const CurveCacheInfo& info,
                        std::vector<Vec3f> positions, const std::vector<float>& widths,
                        std::vector<Vec2f> rootUVs, std::vector<int32_t> guideIds);

/// Root UVs [curves] from a `uv` of scope `scope` with `values` [elements] (uni: as is; vtx or
/// var: each curve's first point; con: the one value for every curve). Empty when the scope
/// is not one of these or the count does not match it.
std::vector<Vec2f> rootUVsFromScope(const CurveCacheInfo& info, const std::string& scope,
                                    const std::vector<Vec2f>& values);

/// The geoScope of a geometry parameter's metadata ("con" when unset, as Alembic reads it).
std::string geoScopeOf(const std::string& meta);

}  // namespace hairsr::abc
