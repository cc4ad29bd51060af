// SPDX-License-Identifier: GPL-3.0-or-later
// Private helpers of io/alembic around the libhdf5 C API: owned ids, a guard that stops HDF5
// from printing its error stack (the library never prints), and the translation of HDF5
// failures into IoError / FormatError with the file name and HDF5's own description.
// Included only by the module's .cpp files; never by a public header.
#pragma once

#include <hdf5.h>

#include <string>
#include <utility>

namespace hairsr::abc {

/// Turns off HDF5's automatic error printing for the current thread while alive (the stack
/// is per thread in thread-safe builds) and restores the previous handler afterwards.
class QuietHdf5 {
public:
    QuietHdf5() {
        H5Eget_auto2(H5E_DEFAULT, &mFunc, &mData);
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    }
    ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, mFunc, mData); }
    QuietHdf5(const QuietHdf5&) = delete;
    QuietHdf5& operator=(const QuietHdf5&) = delete;

private:
    H5E_auto2_t mFunc = nullptr;
    void* mData = nullptr;
};

/// The innermost descriptions on the current HDF5 error stack ("" when it is empty); clears it.
std::string hdf5ErrorText();

/// A new file-access property list (the caller closes it) for reading files that may be
/// damaged or hostile: a read-only POSIX file driver of this module that refuses anything but
/// a regular file (never blocking on a FIFO), reads with pread(2) and zero-fills past the end
/// of the file, and has no metadata accumulator. HDF5 1.10's accumulator copies from wild
/// offsets when a damaged file holds an address past its end (a crash in H5F__accum_read);
/// without it such a read fails with an HDF5 error. Returns a negative id on failure.
hid_t safeReadFapl();

/// A new file-access property list (the caller closes it) for writing: a POSIX file driver of
/// this module with the features of HDF5's own, plus discardWrites(). `bypassPageCache`: the
/// page-aligned middle of each large write goes around the page cache (DirectWriter,
/// direct_write.h); the same bytes reach the file.
hid_t writerFapl(bool bypassPageCache);

/// For a file opened through writerFapl() that is being abandoned (a write failed, the disk is
/// full): every later write and the final truncation succeed without touching the file, so
/// that closing it cannot fail. HDF5 1.10 keeps a file whose H5Fclose failed in its id table
/// and crashes on it at exit (H5_term_library); the temporary file is deleted anyway.
/// Returns false when `file` does not use that driver.
bool discardWrites(hid_t file);

/// An owned HDF5 id of any kind, closed by the matching H5?close.
class Hid {
public:
    Hid() = default;
    explicit Hid(hid_t id) : mId(id) {}
    ~Hid() { reset(); }
    Hid(Hid&& o) noexcept : mId(std::exchange(o.mId, H5I_INVALID_HID)) {}
    Hid& operator=(Hid&& o) noexcept {
        if (this != &o) {
            reset();
            mId = std::exchange(o.mId, H5I_INVALID_HID);
        }
        return *this;
    }
    Hid(const Hid&) = delete;
    Hid& operator=(const Hid&) = delete;

    hid_t get() const { return mId; }
    operator hid_t() const { return mId; }
    bool valid() const { return mId >= 0; }
    hid_t release() { return std::exchange(mId, H5I_INVALID_HID); }
    /// Closes the id; returns the close status (negative on failure).
    herr_t reset();

private:
    hid_t mId = H5I_INVALID_HID;
};

}  // namespace hairsr::abc
