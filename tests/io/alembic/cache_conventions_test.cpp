// SPDX-License-Identifier: GPL-3.0-or-later
// hairsr's cache conventions (docs/formats.md, "The curve cache"): scene units, the per-curve
// root `uv`, strand and guide ids and other per-curve attributes as arbitrary geometry
// parameters, widths always; found where the docs say, in both back ends, and read back.
// Curves hairsr cannot read as polylines are refused, naming the file and the object.
#include <gtest/gtest.h>

#include <cmath>

#include "core/base/error.h"
#include "io/alembic/abc_archive.h"
#include "io/alembic/curve_cache.h"
#include "io/alembic/ogawa_archive.h"
#include "tests/io/alembic/h5_walk.h"
#include "tests/io/alembic/ogawa_listing.h"
#include "tests/io/alembic/test_util.h"

namespace hairsr {
namespace {

using test::ScratchDir;

const std::vector<int32_t> kCounts = {2, 3, 4};
const std::vector<Vec3f> kPoints = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {1, 2, 0},
                                    {2, 0, 0}, {2, 1, 0}, {2, 2, 1}, {2, 3, 1}};

CurveCacheOptions conventionOptions(CacheFormat f) {
    CurveCacheOptions o;
    o.format = f;
    o.metresPerUnit = 0.01;
    o.rootUVs = {{0.125f, 0.25f}, {0.5f, 0.75f}, {1.f, 0.f}};
    o.strandIds = {100, 101, 102};
    o.guideIds = {-1, 0, 0};
    CurveAttribute clump;
    clump.name = "clump_weight";
    clump.floats = {0.5f, 0.25f, 1.f};
    CurveAttribute pair;
    pair.name = "root_pair";
    pair.isInt = true;
    pair.extent = 2;
    pair.ints = {1, 2, 3, 4, 5, 6};
    o.attributes = {clump, pair};
    return o;
}

std::filesystem::path writeConventions(const ScratchDir& dir, CacheFormat f, bool widths) {
    const auto file = dir / (std::string("conv_") + cacheFormatName(f) + ".abc");
    std::vector<float> w;
    if (widths) w.assign(kPoints.size(), 0.002f);
    CurveCacheWriter cw(file, kCounts, w, conventionOptions(f));
    for (int j = 0; j < 3; ++j) cw.writeFrame(kPoints.data());
    cw.finish();
    return file;
}

TEST(CacheConventions, UnitsUvIdsAndWidthsReadBackInBothBackEnds) {
    ScratchDir dir;
    for (CacheFormat f : {CacheFormat::Hdf5, CacheFormat::Ogawa}) {
        SCOPED_TRACE(cacheFormatName(f));
        CurveCacheReader r(writeConventions(dir, f, false));
        const CurveCacheInfo& in = r.info();
        EXPECT_EQ(in.format, f);
        EXPECT_EQ(in.metresPerUnit, 0.01);
        EXPECT_EQ(in.uvScope, "uni");
        EXPECT_EQ(r.rootUVs(), conventionOptions(f).rootUVs);
        EXPECT_EQ(r.strandIds(), (std::vector<int32_t>{100, 101, 102}));
        EXPECT_EQ(r.guideIds(), (std::vector<int32_t>{-1, 0, 0}));
        ASSERT_EQ(in.attributes.size(), 4u);
        const CurveAttributeInfo* pairInfo = in.attribute("root_pair");
        ASSERT_NE(pairInfo, nullptr);
        EXPECT_EQ(pairInfo->pod, "int32");
        EXPECT_EQ(pairInfo->extent, 2);
        EXPECT_EQ(pairInfo->scope, "uni");
        EXPECT_EQ(r.attribute("clump_weight").floats, (std::vector<float>{0.5f, 0.25f, 1.f}));
        EXPECT_EQ(r.attribute("root_pair").ints, (std::vector<int32_t>{1, 2, 3, 4, 5, 6}));
        EXPECT_THROW(r.attribute("no_such"), ValueError);
        // No widths given: 80 um at every point, in centimetres.
        EXPECT_TRUE(in.hasWidths);
        EXPECT_EQ(in.widthScope, "vtx");
        EXPECT_EQ(r.widths(), std::vector<float>(kPoints.size(), float(80e-6 / 0.01)));
        StrandSet s = r.frame(2);
        EXPECT_EQ(s.rootUVs, conventionOptions(f).rootUVs);
        EXPECT_EQ(s.guideIds, (std::vector<int32_t>{-1, 0, 0}));
        EXPECT_EQ(s.widths.size(), kPoints.size());
        s.validate("conventions");
    }
    // Given widths are written as given; the default width follows defaultWidth.
    CurveCacheReader given(writeConventions(dir, CacheFormat::Ogawa, true));
    EXPECT_EQ(given.widths(), std::vector<float>(kPoints.size(), 0.002f));
    CurveCacheOptions o;
    o.defaultWidth = 0.5;
    {
        CurveCacheWriter w(dir / "dw.abc", {2}, {}, o);
        w.writeFrame(kPoints.data());
        w.finish();
    }
    EXPECT_EQ(CurveCacheReader(dir / "dw.abc").widths(), std::vector<float>(2, 0.5f));
    EXPECT_EQ(CurveCacheReader(dir / "dw.abc").info().metresPerUnit, 1.0);
}

bool hasLine(const std::vector<std::string>& lines, const std::string& prefix,
             const std::string& contains = "") {
    for (const auto& l : lines)
        if (l.rfind(prefix, 0) == 0 && l.find(contains) != std::string::npos) return true;
    return false;
}

TEST(CacheConventions, Hdf5NamesAreWhereTheDocsSay) {
    ScratchDir dir;
    const auto lines = test::walkHdf5(writeConventions(dir, CacheFormat::Hdf5, false).string());
    const std::string g = "/ABC/hair/dense/.prop/.geom";
    EXPECT_TRUE(hasLine(lines, "A /ABC@.prop.meta", ";hairsr_metres_per_unit=0.01;"));
    EXPECT_TRUE(hasLine(lines, "A " + g + "/.userProperties@metres_per_unit.smp0 FLOAT size=8",
                        "SCALAR = 0.01"));
    EXPECT_TRUE(hasLine(lines, "A " + g + "@uv.meta",
                        "'arrayExtent=1;geoScope=uni;interpretation=vector;isGeomParam=true;"
                        "podExtent=2;podName=float32_t'"));
    EXPECT_TRUE(hasLine(lines, "D " + g + "/uv.smp0 FLOAT size=4", "SIMPLE(6)"));
    EXPECT_TRUE(hasLine(lines, "A " + g + "@.arbGeomParams.info", "SIMPLE(1) = 0"));
    for (const char* id : {"strand_id", "guide_id"}) {
        EXPECT_TRUE(hasLine(lines, "D " + g + "/.arbGeomParams/" + id + ".smp0 INT size=4 sign=1",
                            "SIMPLE(3)"))
            << id;
        EXPECT_TRUE(hasLine(lines, "A " + g + "/.arbGeomParams@" + id + ".meta",
                            "'arrayExtent=1;geoScope=uni;isGeomParam=true;podExtent=1;"
                            "podName=int32_t'"))
            << id;
    }
    EXPECT_TRUE(hasLine(lines, "D " + g + "/.arbGeomParams/root_pair.smp0 INT", "SIMPLE(6)"));
    EXPECT_TRUE(hasLine(lines, "D " + g + "/width.smp0 FLOAT", "SIMPLE(9)"));
    EXPECT_TRUE(hasLine(lines, "A " + g + "@width.meta", "geoScope=vtx"));
}

TEST(CacheConventions, OgawaNamesAreWhereTheDocsSay) {
    ScratchDir dir;
    test::OgawaListingOptions all;
    all.withArchiveMeta = true;
    const auto lines =
        test::ogawaListing(writeConventions(dir, CacheFormat::Ogawa, false).string(), all);
    const std::string g = "/hair/dense/.geom";
    EXPECT_TRUE(hasLine(lines, "archive meta ", ";hairsr_metres_per_unit=0.01;"));
    EXPECT_TRUE(hasLine(lines, "P " + g + "/.userProperties/metres_per_unit kind=1 pod=11 extent=1"));
    EXPECT_TRUE(hasLine(lines, "S " + g + "/.userProperties/metres_per_unit[0]",
                        "data=7b14ae47e17a843f"));  // 0.01 as a little-endian double
    EXPECT_TRUE(hasLine(lines, "P " + g + "/uv kind=2 pod=10 extent=2",
                        "meta='arrayExtent=1;geoScope=uni;interpretation=vector;isGeomParam=true;"
                        "podExtent=2;podName=float32_t'"));
    EXPECT_TRUE(hasLine(lines, "P " + g + "/.arbGeomParams/strand_id kind=2 pod=6 extent=1",
                        "geoScope=uni"));
    EXPECT_TRUE(hasLine(lines, "S " + g + "/.arbGeomParams/strand_id[0]",
                        "data=640000006500000066000000"));
    EXPECT_TRUE(hasLine(lines, "S " + g + "/.arbGeomParams/guide_id[2]",
                        "data=ffffffff0000000000000000"));
    EXPECT_TRUE(hasLine(lines, "P " + g + "/width kind=2 pod=10 extent=1", "geoScope=vtx"));
}

TEST(CacheConventions, BadConventionOptionsNameTheOption) {
    ScratchDir dir;
    auto expectValueError = [&](const CurveCacheOptions& o, const std::string& fragment) {
        try {
            CurveCacheWriter w(dir / "bad.abc", kCounts, {}, o);
            ADD_FAILURE() << "accepted: " << fragment;
        } catch (const ValueError& e) {
            EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
        }
    };
    CurveCacheOptions o = conventionOptions(CacheFormat::Hdf5);
    o.rootUVs.pop_back();
    expectValueError(o, "rootUVs");
    o = conventionOptions(CacheFormat::Hdf5);
    o.guideIds.push_back(1);
    expectValueError(o, "guideIds");
    o = conventionOptions(CacheFormat::Hdf5);
    o.attributes[0].name = "strand_id";
    expectValueError(o, "reserved");
    o = conventionOptions(CacheFormat::Hdf5);
    o.attributes[1].name = "clump_weight";
    expectValueError(o, "used twice");
    o = conventionOptions(CacheFormat::Hdf5);
    o.attributes[0].scope = "vtx";
    expectValueError(o, "scope");
    o = conventionOptions(CacheFormat::Hdf5);
    o.attributes[1].extent = 5;
    expectValueError(o, "extent");
    o = conventionOptions(CacheFormat::Hdf5);
    o.attributes[0].floats[1] = NAN;
    expectValueError(o, "not finite");
    o = conventionOptions(CacheFormat::Hdf5);
    o.metresPerUnit = 0;
    expectValueError(o, "metresPerUnit");
    EXPECT_EQ(dir.entries(), 0u);  // nothing left behind
    EXPECT_EQ(parseCacheFormat("OGAWA"), CacheFormat::Ogawa);
    EXPECT_EQ(parseCacheFormat("hdf5"), CacheFormat::Hdf5);
    EXPECT_THROW(parseCacheFormat("usd"), ValueError);
}

/// A one-frame curves archive with the given curveBasisAndType, written with the generic
/// archive writer of either back end.
template <typename Archive>
void writeBasis(const std::filesystem::path& file, const uint8_t basis[4]) {
    using abc::Pod;
    Archive a(file, "_ai_Application=test");
    const uint32_t ts = a.addUniformTimeSampling(1.0 / 24, 1.0 / 24);
    auto xform = a.createObject(a.top(), "hair", "schema=AbcGeom_Xform_v3;schemaObjTitle=AbcGeom_Xform_v3:.xform");
    auto xc = a.createCompound(a.properties(xform), ".xform", "schema=AbcGeom_Xform_v3");
    const uint8_t one = 1;
    a.setScalarSample(a.createScalar(xc, ".inherits", Pod::Bool, 1, "", ts), &one);
    auto curves = a.createObject(xform, "dense",
                                 "schema=AbcGeom_Curve_v2;schemaBaseType=AbcGeom_GeomBase_v1;"
                                 "schemaObjTitle=AbcGeom_Curve_v2:.geom");
    auto geom = a.createCompound(a.properties(curves), ".geom", "");
    const double box[6] = {0, 0, 0, 1, 1, 1};
    a.setScalarSample(a.createScalar(geom, ".selfBnds", Pod::F64, 6, "", ts), box);
    const float p[12] = {0, 0, 0, 0, 1, 0, 1, 1, 0, 1, 1, 1};
    a.setArraySample(a.createArray(geom, "P", Pod::F32, 3, "", ts), p, 4);
    const int32_t nv = 4;
    a.setArraySample(a.createArray(geom, "nVertices", Pod::I32, 1, "", ts), &nv, 1);
    a.setScalarSample(a.createScalar(geom, "curveBasisAndType", Pod::U8, 4, "", ts), basis);
    a.close();
}

TEST(CacheConventions, CurvesThatAreNotPolylinesAreRefusedByName) {
    ScratchDir dir;
    struct Case {
        uint8_t basis[4];
        const char* word;  // nullptr: readable
    };
    const Case cases[] = {{{0, 0, 2, 2}, "cubic (b-spline"},
                          {{0, 0, 1, 1}, "cubic (bezier"},
                          {{0, 0, 3, 3}, "cubic (catmull-rom"},
                          {{2, 0, 0, 0}, "variable order"},
                          {{1, 1, 0, 0}, "periodic"},
                          {{1, 0, 1, 1}, nullptr},  // OCurves' default bytes for linear
                          {{1, 0, 0, 0}, nullptr}};
    int n = 0;
    for (const Case& c : cases) {
        for (CacheFormat f : {CacheFormat::Hdf5, CacheFormat::Ogawa}) {
            const auto file = dir / ("basis" + std::to_string(n++) + ".abc");
            if (f == CacheFormat::Hdf5)
                writeBasis<abc::ArchiveWriter>(file, c.basis);
            else
                writeBasis<abc::OgawaArchiveWriter>(file, c.basis);
            if (!c.word) {
                CurveCacheReader r(file);
                EXPECT_EQ(r.frame(0).pointCount(), 4u);
                continue;
            }
            try {
                CurveCacheReader r(file);
                ADD_FAILURE() << file << " read as linear curves";
            } catch (const FormatError& e) {
                const std::string m = e.what();
                EXPECT_NE(m.find(file.filename().string()), std::string::npos) << m;
                EXPECT_NE(m.find("/hair/dense"), std::string::npos) << m;
                EXPECT_NE(m.find(c.word), std::string::npos) << m;
            }
        }
    }
}

}  // namespace
}  // namespace hairsr
