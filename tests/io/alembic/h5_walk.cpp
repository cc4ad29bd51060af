// SPDX-License-Identifier: GPL-3.0-or-later
// Test helper: canonical listing of an HDF5 file (see h5_walk.h).
#include "tests/io/alembic/h5_walk.h"

#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace hairsr::test {

namespace {
struct Quiet {
    Quiet() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};

std::string typeText(hid_t t, bool withSize) {
    char buf[256];
    const H5T_class_t cls = H5Tget_class(t);
    const size_t size = H5Tget_size(t);
    switch (cls) {
    case H5T_INTEGER:
        std::snprintf(buf, sizeof buf, "INT size=%zu sign=%d prec=%zu off=%zu order=%d pad=%d",
                      size, int(H5Tget_sign(t)), H5Tget_precision(t), size_t(H5Tget_offset(t)),
                      int(H5Tget_order(t)), [&] {
                          H5T_pad_t lsb, msb;
                          H5Tget_pad(t, &lsb, &msb);
                          return int(lsb) * 10 + int(msb);
                      }());
        break;
    case H5T_FLOAT: {
        size_t spos, epos, esize, mpos, msize;
        H5Tget_fields(t, &spos, &epos, &esize, &mpos, &msize);
        std::snprintf(buf, sizeof buf,
                      "FLOAT size=%zu prec=%zu order=%d fields=%zu,%zu,%zu,%zu,%zu bias=%zu", size,
                      H5Tget_precision(t), int(H5Tget_order(t)), spos, epos, esize, mpos, msize,
                      H5Tget_ebias(t));
        break;
    }
    case H5T_STRING:
        if (H5Tis_variable_str(t) > 0)
            std::snprintf(buf, sizeof buf, "STRING variable");
        else if (withSize)
            std::snprintf(buf, sizeof buf, "STRING size=%zu pad=%d cset=%d", size,
                          int(H5Tget_strpad(t)), int(H5Tget_cset(t)));
        else
            std::snprintf(buf, sizeof buf, "STRING pad=%d cset=%d", int(H5Tget_strpad(t)),
                          int(H5Tget_cset(t)));
        break;
    default: std::snprintf(buf, sizeof buf, "CLASS%d size=%zu", int(cls), size);
    }
    return buf;
}

std::string spaceText(hid_t s, hssize_t* count) {
    const H5S_class_t c = H5Sget_simple_extent_type(s);
    if (c == H5S_SCALAR) {
        *count = 1;
        return "SCALAR";
    }
    if (c == H5S_NULL) {
        *count = 0;
        return "NULL";
    }
    int rank = H5Sget_simple_extent_ndims(s);
    std::vector<hsize_t> dims(size_t(std::max(rank, 0)));
    H5Sget_simple_extent_dims(s, dims.data(), nullptr);
    std::string out = "SIMPLE(";
    for (int i = 0; i < rank; ++i) out += (i ? "," : "") + std::to_string(dims[size_t(i)]);
    *count = H5Sget_simple_extent_npoints(s);
    return out + ")";
}

/// Values as text: integers in decimal, floats with round-trip precision, strings verbatim.
std::string valuesText(hid_t t, hssize_t count, const std::function<herr_t(hid_t, void*)>& read) {
    if (count <= 0) return "";
    const H5T_class_t cls = H5Tget_class(t);
    std::string out;
    char buf[64];
    if (cls == H5T_INTEGER) {
        const bool sign = H5Tget_sign(t) == H5T_SGN_2;
        std::vector<int64_t> v(static_cast<size_t>(count));
        if (read(sign ? H5T_NATIVE_INT64 : H5T_NATIVE_UINT64, v.data()) < 0) return "<unreadable>";
        for (auto x : v) {
            if (sign)
                std::snprintf(buf, sizeof buf, "%lld ", (long long)x);
            else
                std::snprintf(buf, sizeof buf, "%llu ", (unsigned long long)uint64_t(x));
            out += buf;
        }
    } else if (cls == H5T_FLOAT) {
        std::vector<double> v(static_cast<size_t>(count));
        if (read(H5T_NATIVE_DOUBLE, v.data()) < 0) return "<unreadable>";
        for (auto x : v) {
            std::snprintf(buf, sizeof buf, "%.17g ", x);
            out += buf;
        }
    } else if (cls == H5T_STRING && H5Tis_variable_str(t) <= 0) {
        std::vector<char> s(H5Tget_size(t) * size_t(count) + 1, '\0');
        if (read(t, s.data()) < 0) return "<unreadable>";
        out.assign(s.data(), s.size() - 1);
        out = "'" + out + "'";
    } else {
        out = "<not compared>";
    }
    return out;
}

void listAttrs(hid_t obj, const std::string& path, const std::set<std::string>& ignore,
               std::vector<std::string>& out) {
    H5O_info_t oi;
    H5Oget_info2(obj, &oi, H5O_INFO_NUM_ATTRS);
    for (hsize_t i = 0; i < oi.num_attrs; ++i) {
        hid_t a = H5Aopen_by_idx(obj, ".", H5_INDEX_NAME, H5_ITER_INC, i, H5P_DEFAULT, H5P_DEFAULT);
        char name[1024];
        H5Aget_name(a, sizeof name, name);
        const std::string full = path + "@" + name;
        const bool skip = ignore.count(full) > 0;
        hid_t t = H5Aget_type(a), s = H5Aget_space(a);
        hssize_t n = 0;
        std::string line = "A " + full + " " + typeText(t, !skip) + " " + spaceText(s, &n);
        if (!skip)
            line += " = " + valuesText(t, n, [&](hid_t mt, void* buf) { return H5Aread(a, mt, buf); });
        out.push_back(line);
        H5Tclose(t);
        H5Sclose(s);
        H5Aclose(a);
    }
}

void walkGroup(hid_t g, const std::string& path, const std::set<std::string>& ignore,
               std::vector<std::string>& out, int depth) {
    if (depth > 32) throw std::runtime_error("too deep");
    hid_t gcpl = H5Gget_create_plist(g);
    unsigned order = 0;
    H5Pget_link_creation_order(gcpl, &order);
    H5Pclose(gcpl);
    out.push_back("G " + (path.empty() ? std::string("/") : path) +
                  " crt_order=" + std::to_string(order));
    listAttrs(g, path.empty() ? "/" : path, ignore, out);
    std::vector<std::string> names;
    H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, nullptr,
               [](hid_t, const char* n, const H5L_info_t*, void* d) -> herr_t {
                   static_cast<std::vector<std::string>*>(d)->push_back(n);
                   return 0;
               },
               &names);
    for (const auto& n : names) {
        const std::string child = path + "/" + n;
        H5L_info_t li;
        H5Lget_info(g, n.c_str(), &li, H5P_DEFAULT);
        if (li.type != H5L_TYPE_HARD) {
            out.push_back("L " + child + " non-hard link type " + std::to_string(li.type));
            continue;
        }
        hid_t o = H5Oopen(g, n.c_str(), H5P_DEFAULT);
        H5O_info_t oi;
        H5Oget_info2(o, &oi, H5O_INFO_BASIC);
        if (oi.type == H5O_TYPE_GROUP) {
            walkGroup(o, child, ignore, out, depth + 1);
        } else if (oi.type == H5O_TYPE_DATASET) {
            hid_t t = H5Dget_type(o), s = H5Dget_space(o);
            hssize_t cnt = 0;
            std::string line = "D " + child + " " + typeText(t, true) + " " + spaceText(s, &cnt) +
                               " refcount=" + std::to_string(oi.rc) + " = " +
                               valuesText(t, cnt, [&](hid_t mt, void* buf) {
                                   return H5Dread(o, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
                               });
            out.push_back(line);
            listAttrs(o, child, ignore, out);
            H5Tclose(t);
            H5Sclose(s);
        } else {
            out.push_back("O " + child + " type " + std::to_string(int(oi.type)));
        }
        H5Oclose(o);
    }
}
}  // namespace

std::vector<std::string> walkHdf5(const std::string& file, const std::set<std::string>& ignore) {
    Quiet q;
    hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) throw std::runtime_error("cannot open " + file);
    std::vector<std::string> out;
    unsigned super = 0;
    H5F_info2_t fi;
    if (H5Fget_info2(f, &fi) >= 0) super = fi.super.version;
    out.push_back("superblock=" + std::to_string(super));
    hid_t root = H5Gopen2(f, "/", H5P_DEFAULT);
    walkGroup(root, "", ignore, out, 0);
    H5Gclose(root);
    H5Fclose(f);
    return out;
}

void forEachKeyedDataset(
    const std::string& file,
    const std::function<void(const std::string&, const std::vector<uint8_t>&,
                             const std::array<uint8_t, 16>&)>& fn) {
    Quiet q;
    hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) throw std::runtime_error("cannot open " + file);
    struct Ctx {
        hid_t f;
        const decltype(fn)& cb;
    } ctx{f, fn};
    H5Ovisit2(
        f, H5_INDEX_NAME, H5_ITER_INC,
        [](hid_t loc, const char* name, const H5O_info_t* info, void* d) -> herr_t {
            auto* c = static_cast<Ctx*>(d);
            if (info->type != H5O_TYPE_DATASET) return 0;
            hid_t ds = H5Dopen2(loc, name, H5P_DEFAULT);
            if (H5Aexists(ds, "key") > 0) {
                std::array<uint8_t, 16> key{};
                hid_t a = H5Aopen(ds, "key", H5P_DEFAULT);
                H5Aread(a, H5T_NATIVE_UINT8, key.data());
                H5Aclose(a);
                hid_t t = H5Dget_type(ds), s = H5Dget_space(ds);
                hssize_t n = H5Sget_simple_extent_type(s) == H5S_NULL ? 0
                                                                       : H5Sget_simple_extent_npoints(s);
                std::vector<uint8_t> bytes(size_t(n) * H5Tget_size(t));
                if (n > 0) H5Dread(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
                H5Tclose(t);
                H5Sclose(s);
                c->cb(std::string("/") + name, bytes, key);
            }
            H5Dclose(ds);
            return 0;
        },
        &ctx, H5O_INFO_BASIC);
    H5Fclose(f);
}

bool sameObject(const std::string& file, const std::string& a, const std::string& b) {
    Quiet q;
    hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) throw std::runtime_error("cannot open " + file);
    H5O_info_t ia, ib;
    const bool ok = H5Oget_info_by_name2(f, a.c_str(), &ia, H5O_INFO_BASIC, H5P_DEFAULT) >= 0 &&
                    H5Oget_info_by_name2(f, b.c_str(), &ib, H5O_INFO_BASIC, H5P_DEFAULT) >= 0;
    H5Fclose(f);
    return ok && ia.addr == ib.addr;
}

}  // namespace hairsr::test
