// SPDX-License-Identifier: GPL-3.0-or-later
// The per-format readers and writers behind readCurves()/writeCurves(). They return file units
// (no scaling, no final validate()); use readCurves()/writeCurves() unless you need one format.
#pragma once

#include <filesystem>

#include "io/curves/curve_formats.h"

namespace hairsr {

StrandSet readCyHair(const std::filesystem::path& path, CurveReadInfo& info);
void writeCyHair(const std::filesystem::path& path, const StrandSet& strands);

StrandSet readUscData(const std::filesystem::path& path, CurveReadInfo& info);
void writeUscData(const std::filesystem::path& path, const StrandSet& strands);

StrandSet readTressFx(const std::filesystem::path& path, CurveReadInfo& info);
void writeTressFx(const std::filesystem::path& path, const StrandSet& strands);

}  // namespace hairsr
