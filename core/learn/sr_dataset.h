// SPDX-License-Identifier: GPL-3.0-or-later
// A store of SR training samples (pairs of LR guide images and HR targets with their static
// channels and masks), all of one shape, saved to and read from HDF5 (the HDF5 code is a leaf).
//
// File layout (HDF5, one group "/sr_dataset" with attributes version, count, h, w, factor,
// channels, static_channels and float32 data sets): lr [N x C x h x w], stat [N x S x H x W],
// hr [N x C x H x W], mask [N x H x W], and when any sample has guides guide_mask [N x H x W]
// and guide_values [N x C x H x W].
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "core/sr/sr_model.h"

namespace hairsr {

class SrDataset {
public:
    /// Adds a sample after validating it (ValueError naming the sample index); every sample
    /// must have the shape of the first (h, w, factor, channels, static channels) and an hr
    /// target. An empty mask is stored as all ones.
    void append(SrSample sample);
    std::size_t size() const { return mSamples.size(); }
    bool empty() const { return mSamples.empty(); }
    const SrSample& get(std::size_t i) const { return mSamples.at(i); }
    const std::vector<SrSample>& samples() const { return mSamples; }

    /// Shape of the samples (0 while empty).
    int h() const { return empty() ? 0 : mSamples[0].h; }
    int w() const { return empty() ? 0 : mSamples[0].w; }
    int factor() const { return empty() ? 0 : mSamples[0].factor; }
    int channels() const { return empty() ? 0 : mSamples[0].channels; }
    int staticChannels() const { return empty() ? 0 : mSamples[0].staticChannels; }
    /// What the deformation channels hold ("rotation" or "displacement", SrConfig::field);
    /// files written before the field existed read as "displacement".
    const std::string& field() const { return mField; }
    /// ValueError for another name, or for a field other than the current one once samples exist.
    void setField(const std::string& field);

    /// The shape fields of a model config for this data (channels, static channels, factor,
    /// LR grid, field); architecture fields keep their defaults.
    SrConfig shapeConfig() const;

    /// Per-channel normalisation from this data: deformation mean/std over the LR texels and
    /// the masked HR target texels, static mean/std over all HR texels. A std below 1e-8 (or
    /// of a constant channel) becomes 1. Fills config.mean/scale/staticMean/staticScale. With
    /// length units (config.unitChannel, config.field) they are of the values divided by the
    /// local unit, as the network sees them.
    void computeNormalisation(SrConfig& config) const;

    /// Writes the data set atomically (IoError). 
    void save(const std::filesystem::path& file) const;
    /// Reads a file written by save(): IoError when it cannot be opened, FormatError when it
    /// is not an SR data set or its sizes do not add up.
    static SrDataset load(const std::filesystem::path& file);

private:
    std::vector<SrSample> mSamples;
    std::string mField = "displacement";
};

}  // namespace hairsr
