// SPDX-License-Identifier: GPL-3.0-or-later
// Owned HDF5 ids and the HDF5 error-stack text used in IoError / FormatError messages.
#include "io/alembic/hdf5_util.h"

namespace hairsr::abc {

namespace {
struct WalkState {
    std::string text;
    int count = 0;
};

herr_t collect(unsigned n, const H5E_error2_t* err, void* data) {
    auto* s = static_cast<WalkState*>(data);
    if (s->count >= 2 || !err || !err->desc || !*err->desc) return 0;
    if (!s->text.empty()) s->text += "; ";
    s->text += err->desc;
    if (err->func_name) s->text += std::string(" (in ") + err->func_name + ")";
    ++s->count;
    return 0;
}
}  // namespace

std::string hdf5ErrorText() {
    WalkState s;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect, &s);
    H5Eclear2(H5E_DEFAULT);
    return s.text.empty() ? std::string("no HDF5 error details") : s.text;
}

herr_t Hid::reset() {
    if (mId < 0) return 0;
    hid_t id = std::exchange(mId, H5I_INVALID_HID);
    switch (H5Iget_type(id)) {
    case H5I_FILE: return H5Fclose(id);
    case H5I_GROUP: return H5Gclose(id);
    case H5I_DATASET: return H5Dclose(id);
    case H5I_ATTR: return H5Aclose(id);
    case H5I_DATASPACE: return H5Sclose(id);
    case H5I_DATATYPE: return H5Tclose(id);
    case H5I_GENPROP_LST: return H5Pclose(id);
    default: return H5Idec_ref(id) < 0 ? -1 : 0;
    }
}

}  // namespace hairsr::abc
