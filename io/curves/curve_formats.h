// SPDX-License-Identifier: GPL-3.0-or-later
// Reading and writing strand curves in the formats grooms come in (layouts:
// docs/hair-formats.md): cyHair `.hair` (Cem Yuksel), USC-HairSalon `.data` (Hu et al. 2015),
// AMD TressFX 4 `.tfx`, OBJ polylines, and (dispatch only) Alembic caches, HDF5 or Ogawa.
//
// Every reader checks every count against the file size before it allocates, so a corrupt or
// hostile file gives a FormatError naming the file and the byte offset (or the strand), never
// a crash or a huge allocation; positions and widths are then checked by StrandSet::validate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/strand/strand_set.h"

namespace hairsr {

enum class CurveFormat {
    Auto,          ///< detect (detectCurveFormat)
    CyHair,        ///< `.hair`, magic "HAIR"
    UscData,       ///< `.data`, no magic
    TressFx,       ///< `.tfx`, version 4.0
    ObjPolylines,  ///< `.obj`, `l` records
    AlembicCache   ///< `.abc`, HDF5 or Ogawa back end (read by io/alembic)
};

/// "auto", "hair", "data", "tfx", "obj", "abc" (also "cyhair", "usc", "tressfx", "alembic";
/// case-insensitive). Throws ValueError listing the valid names otherwise.
CurveFormat parseCurveFormat(const std::string& name);
/// The short name parseCurveFormat() accepts ("hair", "data", ...; "auto" for Auto).
std::string curveFormatName(CurveFormat f);

/// By magic where there is one (cyHair "HAIR"; the HDF5 signature and "Ogawa" for Alembic),
/// else by extension (`.hair`, `.data`, `.tfx`, `.obj`, `.abc`, case-insensitive), else
/// TressFX when the file starts with its version float 4.0. Throws IoError when the file
/// cannot be opened, FormatError when neither magic nor extension tells.
CurveFormat detectCurveFormat(const std::filesystem::path& path);

/// What a reader saw beyond the strands it returns.
struct CurveReadInfo {
    CurveFormat format = CurveFormat::Auto;  ///< the format actually read
    size_t fileStrands = 0;                  ///< strands stored in the file, empty ones included
    size_t emptyFollicles = 0;  ///< USC strands of 0 or 1 point: left out of the result
    std::vector<uint8_t> pinned;  ///< [points] 1 where TressFX inverse mass w == 0; else empty
};

/// Reads strands. `unitScale` (> 0, finite) multiplies positions and widths (file units to
/// scene units). Per format:
/// - cyHair: all flag combinations; the segments array or the default segment count; thickness
///   -> widths (the default thickness when the array is absent and it is > 0); transparency
///   and colours are skipped (but must be inside the file). 1-point strands are kept.
/// - USC `.data`: strands of 0 or 1 point are empty follicles: they are not returned, and
///   are counted in `info->emptyFollicles`.
/// - TressFX 4: vertices per strand from the header; float4 positions (w == 0 -> info->pinned);
///   per-strand thickness -> widths; strand UVs -> rootUVs; per-vertex UVs and colours skipped.
/// - OBJ: readPolylines() (no widths).
/// - Alembic (HDF5 or Ogawa): the first frame of the first curves object (CurveCacheReader::
///   frame): widths, root UVs from `uv`, guide ids from `guide_id`.
/// Throws IoError (cannot open), FormatError (structure: file + byte offset), ValueError
/// (not finite: file, strand, point; bad unitScale).
StrandSet readCurves(const std::filesystem::path& path, CurveFormat format = CurveFormat::Auto,
                     double unitScale = 1.0, CurveReadInfo* info = nullptr);

/// Writes strands, atomically (temporary file + rename). Auto picks the format by the target's
/// extension. Per format:
/// - cyHair: segments + points (+ thickness when widths are present); every strand 1..65536
///   points.
/// - USC `.data`: positions only.
/// - TressFX 4: every strand must have the same power-of-two point count in 4..64 (resample
///   with resampleByArcLength first); w = 0 (pinned) for points 0 and 1, 1 elsewhere; strand
///   UVs from rootUVs; thickness = the mean width of each strand.
/// - OBJ: writeObjPolylines() (positions only; strands of >= 2 points).
/// - Alembic: not here (FormatError: use io/alembic's cache writer).
/// Throws ValueError for strands the format cannot hold or that fail validate(), IoError when
/// the file cannot be written.
void writeCurves(const std::filesystem::path& path, const StrandSet& strands,
                 CurveFormat format = CurveFormat::Auto);

}  // namespace hairsr
