// SPDX-License-Identifier: GPL-3.0-or-later
// Training data of the per-strand decoder (core/sr/sr_strand_features.h): one simulated groom
// per shard file, with its rest pose and, frame by frame, the guides' and the dense strands'
// offsets from rest in head space (the head's rigid motion undone). The decoder's descriptors
// are recomputed from the rest pose when a shard is read, so a new descriptor needs no new
// simulation. `hairsr dataset --out DIR` writes DIR/shard-NNNNN.h5 (one per scene, resumable:
// a shard that reads back is kept); `hairsr train --data DIR` reads them.
//
// Shard layout (HDF5, group "/strand_scene"; attributes version, samples P, guides G, dense N,
// frames T): float32 data sets guide_rest [G x P x 3], guide_len [G x P], guide_uv [G x 2],
// guide_frame [G x 12] (origin, tangent, bitangent, normal), the same for dense_*, is_guide [N],
// guide_offsets [T x G x P x 3], dense_offsets [T x N x P x 3], scalars [4] (metres per unit,
// gravity direction x, y, z), and the text `spec` (uint8: the scene's description, JSON).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/gi/bound_strands.h"

namespace hairsr {

struct StrandScene {
    std::string spec;                 ///< JSON text: how the scene was made (procedural spec, substeps)
    double metresPerUnit = 1.0;
    Vec3d down{0, -1, 0};             ///< gravity direction
    int frames = 0;                   ///< T consecutive frames, the first at rest
    BoundStrands guides, dense;       ///< rest pose (rest, restLengths, uvs, frames; root bindings
                                      ///< only counted, not read from a shard)
    std::vector<uint8_t> isGuide;     ///< [N] dense strands that are guides (not trained on)
    std::vector<float> guideOffsets;  ///< [T x G x P x 3] head space, scene units
    std::vector<float> denseOffsets;  ///< [T x N x P x 3] head space, scene units

    uint32_t samples() const { return dense.samples; }
    /// Throws ValueError naming `where` when the arrays do not match the counts.
    void validate(const std::string& where) const;
    /// The scene with only the dense strands `keep` (indices, ascending).
    StrandScene subset(const std::vector<size_t>& keep) const;
};

/// Writes a shard atomically (IoError).
void saveStrandScene(const std::filesystem::path& file, const StrandScene& scene);
/// Reads a shard: IoError when it cannot be opened, FormatError when it is not a shard or its
/// sizes do not add up.
StrandScene loadStrandScene(const std::filesystem::path& file);

/// The shard files of a folder (shard-*.h5), sorted by name; ValueError when there are none.
std::vector<std::filesystem::path> strandShards(const std::filesystem::path& folder);
/// Shard file name of scene `index`: shard-00042.h5.
std::string strandShardName(int index);

}  // namespace hairsr
