// SPDX-License-Identifier: GPL-3.0-or-later
// Test helper: walks an HDF5 file with libhdf5 and lists every group, dataset and attribute
// with its HDF5 type (class, size, sign, precision, order, string pad/charset), dataspace
// (kind and dims), values, link-creation-order flags and hard-link reference counts, one
// line each, sorted. Two files with equal listings match at the h5dump level (dataset file
// offsets are not listed).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <vector>

namespace hairsr::test {

/// `ignoreValues`: attribute paths ("/ABC@.prop.meta") whose string size and value are left
/// out (metadata text that legitimately differs).
std::vector<std::string> walkHdf5(const std::string& file,
                                  const std::set<std::string>& ignoreValues = {});

/// Calls `fn(path, raw little-endian bytes, key)` for every dataset that has a `key`
/// attribute of 16 bytes.
void forEachKeyedDataset(
    const std::string& file,
    const std::function<void(const std::string&, const std::vector<uint8_t>&,
                             const std::array<uint8_t, 16>&)>& fn);

/// True when the two paths name the same HDF5 object (hard links).
bool sameObject(const std::string& file, const std::string& a, const std::string& b);

}  // namespace hairsr::test
