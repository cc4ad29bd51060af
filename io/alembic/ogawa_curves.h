// SPDX-License-Identifier: GPL-3.0-or-later
// CurveCacheReader's Ogawa back end: the first AbcGeom Curves object of an Ogawa archive,
// read through ogawa_archive.h. Private to io/alembic.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "io/alembic/curve_cache.h"
#include "io/alembic/ogawa_archive.h"

namespace hairsr {

class CurveCacheReader::OgawaCurves {
public:
    /// Throws FormatError (naming the file and object) for anything that is not a readable
    /// linear-curves archive.
    explicit OgawaCurves(std::shared_ptr<const abc::ogawa::Reader> file);

    const CurveCacheInfo& info() const { return mInfo; }
    void readPositions(int sample, std::vector<Vec3f>& out) const;
    void readVelocities(int sample, std::vector<Vec3f>& out) const;
    std::vector<float> widths() const;
    Box3d bounds(int sample) const;
    std::vector<Vec2f> rootUVs() const;
    CurveAttribute attribute(const std::string& name) const;
    const std::string& fileName() const { return mArchive.fileName(); }

private:
    void findCurves();
    void readGeom();
    void checkSample(int sample) const;
    /// Sample `sample` of a property that may hold fewer samples than P (Alembic clamps).
    static uint32_t clamp(const abc::OgawaProperty& p, int sample);
    [[noreturn]] void bad(const std::string& what) const;

    abc::OgawaArchiveReader mArchive;
    CurveCacheInfo mInfo;
    abc::OgawaObject mCurves;
    abc::OgawaProperty mP, mNVertices, mBasis, mBounds, mWidth, mVelocities, mUv;
    bool mHasBounds = false, mHasUv = false;
    std::vector<abc::OgawaProperty> mArb;  // .arbGeomParams members
    size_t mPoints = 0;
};

}  // namespace hairsr
