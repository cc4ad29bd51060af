// SPDX-License-Identifier: GPL-3.0-or-later
// Owned HDF5 ids and the HDF5 error-stack text used in IoError / FormatError messages.
#include "io/alembic/hdf5_util.h"

#include <new>

#include "io/alembic/direct_write.h"

#include <H5FDpublic.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <mutex>

namespace hairsr::abc {

namespace {
struct WalkState {
    std::string text;
    int count = 0;
};

/// Called from inside HDF5's C code: no C++ exception may leave it (std::bad_alloc from the
/// string appends ends the walk instead).
herr_t collect(unsigned n, const H5E_error2_t* err, void* data) noexcept {
    auto* s = static_cast<WalkState*>(data);
    if (s->count >= 2 || !err || !err->desc || !*err->desc) return 0;
    try {
        if (!s->text.empty()) s->text += "; ";
        // One line: HDF5's descriptions can hold newlines (a ctime() inside them).
        const size_t n = strnlen(err->desc, 200);
        for (size_t i = 0; i < n; ++i) {
            const char c = err->desc[i];
            s->text += (c == '\n' || c == '\r' || c == '\t') ? ' ' : c;
        }
        if (err->func_name) s->text += std::string(" (in ") + err->func_name + ")";
    } catch (...) {
        return -1;
    }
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

// The POSIX file drivers behind safeReadFapl() and writerFapl(). Every callback is plain
// C-style code that reports failures through HDF5's error stack; nothing here can throw.
namespace {

struct PosixFile {
    H5FD_t pub;  // must be first: HDF5 sees a pointer to it
    int fd;
    haddr_t eoa, eof;
    dev_t dev;
    ino_t ino;
    bool writable;
    bool discard;  // discardWrites(): writes and truncation succeed without touching the file
    DirectWriter* direct;  // writes (large ones around the page cache); null when read-only
};

void pushError(const char* func, H5E_minor_t minor, const char* what) {
    H5Epush2(H5E_DEFAULT, __FILE__, func, __LINE__, H5E_ERR_CLS, H5E_VFL, minor, "%s", what);
}

H5FD_t* posixOpen(const char* name, unsigned flags, bool allowWrite, bool bypassPageCache) {
    const bool write = (flags & (H5F_ACC_RDWR | H5F_ACC_TRUNC | H5F_ACC_CREAT | H5F_ACC_EXCL)) != 0;
    if (write && !allowWrite) {
        pushError("posixOpen", H5E_BADVALUE, "the hairsr read-only driver cannot write");
        return nullptr;
    }
    int oflags = O_CLOEXEC | (write ? O_RDWR : O_RDONLY | O_NONBLOCK);
    if (flags & H5F_ACC_CREAT) oflags |= O_CREAT;
    if (flags & H5F_ACC_TRUNC) oflags |= O_TRUNC;
    if (flags & H5F_ACC_EXCL) oflags |= O_EXCL;
    const int fd = ::open(name, oflags, 0666);
    if (fd < 0) {
        pushError("posixOpen", H5E_CANTOPENFILE, std::strerror(errno));
        return nullptr;
    }
    struct stat st;
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(fd);
        pushError("posixOpen", H5E_CANTOPENFILE, "not a regular file");
        return nullptr;
    }
    if (!write) {
        const int fl = ::fcntl(fd, F_GETFL);
        if (fl >= 0) ::fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
    }
    auto* f = static_cast<PosixFile*>(std::calloc(1, sizeof(PosixFile)));
    if (!f) {
        ::close(fd);
        pushError("posixOpen", H5E_CANTALLOC, "out of memory");
        return nullptr;
    }
    f->fd = fd;
    f->eof = haddr_t(st.st_size);
    f->dev = st.st_dev;
    f->ino = st.st_ino;
    f->writable = write;
    if (write) {
        f->direct = new (std::nothrow) DirectWriter(fd, bypassPageCache);
        if (!f->direct) {
            ::close(fd);
            std::free(f);
            pushError("posixOpen", H5E_CANTALLOC, "out of memory");
            return nullptr;
        }
    }
    return &f->pub;
}

H5FD_t* readOpen(const char* name, unsigned flags, hid_t, haddr_t) {
    return posixOpen(name, flags, false, false);
}
H5FD_t* writeOpen(const char* name, unsigned flags, hid_t, haddr_t) {
    return posixOpen(name, flags, true, false);
}
H5FD_t* directWriteOpen(const char* name, unsigned flags, hid_t, haddr_t) {
    return posixOpen(name, flags, true, true);
}

herr_t posixClose(H5FD_t* file) {
    auto* f = reinterpret_cast<PosixFile*>(file);
    delete f->direct;  // before the descriptor it writes through
    const int rc = ::close(f->fd);
    const bool discard = f->discard;
    std::free(f);
    if (rc != 0 && !discard) {
        pushError("posixClose", H5E_CANTCLOSEFILE, std::strerror(errno));
        return -1;
    }
    return 0;
}

int posixCmp(const H5FD_t* a, const H5FD_t* b) {
    const auto* x = reinterpret_cast<const PosixFile*>(a);
    const auto* y = reinterpret_cast<const PosixFile*>(b);
    if (x->dev != y->dev) return x->dev < y->dev ? -1 : 1;
    if (x->ino != y->ino) return x->ino < y->ino ? -1 : 1;
    return 0;
}

herr_t readQuery(const H5FD_t*, unsigned long* flags) {
    if (flags) *flags = 0;  // no metadata accumulator, no aggregation, no data sieve
    return 0;
}
herr_t writeQuery(const H5FD_t*, unsigned long* flags) {
    // What HDF5's own POSIX driver offers for writing (the files come out the same).
    if (flags)
        *flags = H5FD_FEAT_AGGREGATE_METADATA | H5FD_FEAT_ACCUMULATE_METADATA |
                 H5FD_FEAT_DATA_SIEVE | H5FD_FEAT_AGGREGATE_SMALLDATA |
                 H5FD_FEAT_DEFAULT_VFD_COMPATIBLE;
    return 0;
}

haddr_t posixGetEoa(const H5FD_t* file, H5FD_mem_t) {
    return reinterpret_cast<const PosixFile*>(file)->eoa;
}
herr_t posixSetEoa(H5FD_t* file, H5FD_mem_t, haddr_t addr) {
    reinterpret_cast<PosixFile*>(file)->eoa = addr;
    return 0;
}
haddr_t posixGetEof(const H5FD_t* file, H5FD_mem_t) {
    return reinterpret_cast<const PosixFile*>(file)->eof;
}
herr_t posixGetHandle(H5FD_t* file, hid_t, void** handle) {
    if (!handle) return -1;
    *handle = file;  // discardWrites() needs the driver's own struct
    return 0;
}

bool badRange(haddr_t addr, size_t size) {
    return addr == HADDR_UNDEF || addr > haddr_t(INT64_MAX) || size > size_t(INT64_MAX) ||
           addr + haddr_t(size) < addr || addr + haddr_t(size) > haddr_t(INT64_MAX);
}

herr_t posixRead(H5FD_t* file, H5FD_mem_t, hid_t, haddr_t addr, size_t size, void* buf) {
    auto* f = reinterpret_cast<PosixFile*>(file);
    if (badRange(addr, size)) {
        pushError("posixRead", H5E_OVERFLOW, "read at an address outside the file");
        return -1;
    }
    // HDF5 reads a little past the end of a file only speculatively (an object header's
    // first bytes); a larger read past the end of a file opened for reading comes from a
    // damaged size or address (a B-tree node "of 4 TB") and is refused before HDF5 fills
    // gigabytes with zeros.
    constexpr haddr_t kSlack = 1 << 16;
    if (!f->writable && addr + haddr_t(size) > f->eof + kSlack) {
        pushError("posixRead", H5E_OVERFLOW, "read past the end of the file (damaged size?)");
        return -1;
    }
    auto* out = static_cast<unsigned char*>(buf);
    // Past the end of the file reads as zeros (as HDF5's own POSIX driver does).
    const size_t inFile =
        addr >= f->eof ? 0 : size_t(std::min<haddr_t>(haddr_t(size), f->eof - addr));
    size_t done = 0;
    while (done < inFile) {
        const ssize_t n = ::pread(f->fd, out + done, inFile - done, off_t(addr + done));
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            pushError("posixRead", H5E_READERROR, std::strerror(errno));
            return -1;
        }
        if (n == 0) break;  // the file shrank: zeros below
        done += size_t(n);
    }
    std::memset(out + done, 0, size - done);
    return 0;
}

herr_t posixWrite(H5FD_t* file, H5FD_mem_t, hid_t, haddr_t addr, size_t size, const void* buf) {
    auto* f = reinterpret_cast<PosixFile*>(file);
    if (!f->writable) {
        pushError("posixWrite", H5E_WRITEERROR, "the file is open read-only");
        return -1;
    }
    if (f->discard) return 0;
    if (badRange(addr, size)) {
        pushError("posixWrite", H5E_OVERFLOW, "write at an address outside the file");
        return -1;
    }
    if (!f->direct->writeAt(buf, size, uint64_t(addr))) {
        pushError("posixWrite", H5E_WRITEERROR, std::strerror(errno));
        return -1;
    }
    if (addr + size > f->eof) f->eof = addr + size;
    return 0;
}

herr_t posixTruncate(H5FD_t* file, hid_t, hbool_t) {
    auto* f = reinterpret_cast<PosixFile*>(file);
    if (!f->writable || f->discard || f->eoa == f->eof) return 0;
    if (::ftruncate(f->fd, off_t(f->eoa)) != 0) {
        pushError("posixTruncate", H5E_SEEKERROR, std::strerror(errno));
        return -1;
    }
    f->eof = f->eoa;
    return 0;
}

struct Driver {
    const char* name;
    bool write;
    bool direct;
    hid_t id = H5I_INVALID_HID;
    H5FD_class_t cls;
};
Driver gRead{"hairsr_safe_read", false, false, H5I_INVALID_HID, {}};
Driver gWrite{"hairsr_posix_write", true, false, H5I_INVALID_HID, {}};
Driver gDirectWrite{"hairsr_direct_write", true, true, H5I_INVALID_HID, {}};

herr_t terminateDrivers() {
    // HDF5 is shutting down (H5close or exit): register again if it restarts.
    gRead.id = gWrite.id = gDirectWrite.id = H5I_INVALID_HID;
    return 0;
}

hid_t driverId(Driver& d) {
    static std::mutex mutex;
    std::lock_guard<std::mutex> lock(mutex);
    if (d.id >= 0 && H5Iis_valid(d.id) > 0) return d.id;
    std::memset(&d.cls, 0, sizeof d.cls);
    d.cls.name = d.name;
    d.cls.maxaddr = haddr_t(INT64_MAX);
    d.cls.fc_degree = H5F_CLOSE_WEAK;
    d.cls.terminate = terminateDrivers;
    d.cls.open = !d.write ? readOpen : d.direct ? directWriteOpen : writeOpen;
    d.cls.close = posixClose;
    d.cls.cmp = posixCmp;
    d.cls.query = d.write ? writeQuery : readQuery;
    d.cls.get_eoa = posixGetEoa;
    d.cls.set_eoa = posixSetEoa;
    d.cls.get_eof = posixGetEof;
    d.cls.get_handle = posixGetHandle;
    d.cls.read = posixRead;
    d.cls.write = posixWrite;
    d.cls.truncate = posixTruncate;
    const H5FD_mem_t map[H5FD_MEM_NTYPES] = H5FD_FLMAP_DICHOTOMY;
    std::memcpy(d.cls.fl_map, map, sizeof map);
    d.id = H5FDregister(&d.cls);
    return d.id;
}

hid_t faplWith(Driver& d) {
    const hid_t driver = driverId(d);
    if (driver < 0) return H5I_INVALID_HID;
    const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (fapl < 0) return H5I_INVALID_HID;
    if (H5Pset_driver(fapl, driver, nullptr) < 0) {
        H5Pclose(fapl);
        return H5I_INVALID_HID;
    }
    return fapl;
}

}  // namespace

hid_t safeReadFapl() { return faplWith(gRead); }
hid_t writerFapl(bool bypassPageCache) { return faplWith(bypassPageCache ? gDirectWrite : gWrite); }

bool discardWrites(hid_t file) {
    if (gWrite.id < 0 && gDirectWrite.id < 0) return false;
    hid_t fapl = H5Fget_access_plist(file);
    if (fapl < 0) return false;
    const hid_t driver = H5Pget_driver(fapl);
    const bool ours = driver >= 0 && (driver == gWrite.id || driver == gDirectWrite.id);
    void* handle = nullptr;
    const bool ok = ours && H5Fget_vfd_handle(file, fapl, &handle) >= 0 && handle;
    H5Pclose(fapl);
    if (ok) static_cast<PosixFile*>(handle)->discard = true;
    return ok;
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
