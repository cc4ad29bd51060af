// SPDX-License-Identifier: GPL-3.0-or-later
// Triangle meshes and polylines from the files DCC tools write (OBJ, PLY, FBX, glTF/GLB, Collada,
// STL, ... through assimp), and plain-text OBJ writers for meshes and polylines.
//
// assimp lives only in mesh_import.cpp; nothing here exposes its types.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/base/tri_mesh.h"
#include "core/strand/strand_set.h"

namespace hairsr {

/// Reads a triangle mesh through assimp (coordinates in text formats within one float32 ulp of
/// the decimal: assimp's number parser is not correctly rounded): polygons are triangulated, node transforms are applied
/// (coordinates stay in the file's own units: no unit conversion), and vertices at bitwise
/// identical positions are joined, also across the meshes that are merged (normal, UV and
/// material seams do not split the surface). Triangles that become degenerate by the join (two
/// equal indices) are dropped; points and lines in the file are ignored.
///
/// `object` selects what is read: every mesh instanced below a node of that name (OBJ `o`/`g`
/// names, assimp node names) and every mesh of that name; empty = all meshes merged.
/// The result's `name` is `object`, or the single mesh's name, or the file's stem.
///
/// Throws IoError when the file is missing or unreadable, FormatError naming the file and
/// assimp's message when assimp rejects it or it holds no triangles, ValueError when `object`
/// is not found (the message lists the names that exist) or a vertex is not finite.
TriMesh readMesh(const std::filesystem::path& path, const std::string& object = "");

/// Names of the objects in a mesh file, in file order without repeats: nodes that hold meshes
/// (directly or below them, the root excepted) and the meshes' own names. Any of these can be
/// passed to readMesh(). Throws as readMesh().
std::vector<std::string> listMeshObjects(const std::filesystem::path& path);

/// The polylines of a file (OBJ `l` records; assimp's aiPrimitiveType_LINE), as strands in file
/// order, node transforms applied, file units. No widths. Coordinates of text formats come back
/// within one float32 ulp of the decimal (assimp's number parser is not correctly rounded).
///
/// assimp splits every polyline into 2-point segments; consecutive segments are joined back into
/// one strand when the next segment starts where the last one ended (same vertex, or bitwise the
/// same position). Known limit: two polylines in a row where the second starts exactly at the
/// tip of the first come back as one strand.
///
/// Throws IoError/FormatError as readMesh(), FormatError when the file has no line primitives,
/// ValueError (strand, point) for a position that is not finite.
StrandSet readPolylines(const std::filesystem::path& path);

/// Writes `mesh` as a text OBJ (`o` name when it has one, `v` with 9 significant digits, which
/// read back as the same float32, 1-based `f`). Atomic (temporary file + rename).
/// Throws ValueError for an invalid mesh, IoError when the file cannot be written.
void writeObjMesh(const std::filesystem::path& path, const TriMesh& mesh);

/// Writes strands as a text OBJ: `v` records and one `l` record per strand. Widths and per-strand
/// data are not stored. Throws ValueError for a strand with fewer than 2 points (OBJ `l` needs
/// two) or invalid strands, IoError when the file cannot be written. Atomic.
void writeObjPolylines(const std::filesystem::path& path, const StrandSet& strands);

}  // namespace hairsr
