// SPDX-License-Identifier: GPL-3.0-or-later
// libpng leaf.
#include "io/image/png.h"

#include <png.h>

#include <cstdio>
#include <memory>
#include <string>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/base/input_file.h"

namespace hairsr {

namespace {
struct FileCloser {
    void operator()(FILE* f) const { if (f) std::fclose(f); }
};
using FilePtr = std::unique_ptr<FILE, FileCloser>;

[[noreturn]] void pngError(png_structp png, png_const_charp message) {
    auto* what = static_cast<std::string*>(png_get_error_ptr(png));
    if (what) *what = message;
    png_longjmp(png, 1);
}
void pngWarning(png_structp, png_const_charp) {}

int colorType(int channels) {
    switch (channels) {
    case 1: return PNG_COLOR_TYPE_GRAY;
    case 2: return PNG_COLOR_TYPE_GRAY_ALPHA;
    case 3: return PNG_COLOR_TYPE_RGB;
    case 4: return PNG_COLOR_TYPE_RGBA;
    default: return -1;
    }
}
}  // namespace

void writePng(const std::filesystem::path& path, const Image8& image) {
    const int type = colorType(image.channels);
    if (type < 0 || image.width <= 0 || image.height <= 0 ||
        image.pixels.size() != size_t(image.width) * image.height * image.channels)
        throw ValueError(path.string() + ": cannot write a " + std::to_string(image.width) + "x" +
                         std::to_string(image.height) + "x" + std::to_string(image.channels) +
                         " image as PNG");
    AtomicFile out(path);
    {
        FilePtr f(std::fopen(out.tempPath().c_str(), "wb"));
        if (!f) throw IoError(path.string() + ": cannot create file");
        std::string what;
        png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &what, pngError, pngWarning);
        png_infop info = png ? png_create_info_struct(png) : nullptr;
        if (!png || !info) {
            png_destroy_write_struct(&png, &info);
            throw IoError(path.string() + ": out of memory in libpng");
        }
        if (setjmp(png_jmpbuf(png))) {
            png_destroy_write_struct(&png, &info);
            throw IoError(path.string() + ": PNG write failed: " + what);
        }
        png_init_io(png, f.get());
        png_set_IHDR(png, info, image.width, image.height, 8, type, PNG_INTERLACE_NONE,
                     PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
        png_write_info(png, info);
        for (int y = 0; y < image.height; ++y)
            png_write_row(png, image.at(0, y));
        png_write_end(png, nullptr);
        png_destroy_write_struct(&png, &info);
        if (std::fflush(f.get()) != 0) throw IoError(path.string() + ": write failed");
    }
    out.commit();
}

Image8 readPng(const std::filesystem::path& path) {
    uint64_t fileBytes = 0;
    FilePtr f(openInputFile(path, "", &fileBytes));  // refuses FIFOs, devices, directories
    unsigned char sig[8];
    if (std::fread(sig, 1, 8, f.get()) != 8 || png_sig_cmp(sig, 0, 8) != 0)
        throw FormatError(path.string() + ": not a PNG file");
    // Everything libpng's longjmp may skip over lives outside this frame's locals: the error
    // text and the image are owned through pointers fixed before setjmp().
    auto what = std::make_unique<std::string>();
    auto img = std::make_unique<Image8>();
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, what.get(), pngError, pngWarning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info) {
        png_destroy_read_struct(&png, &info, nullptr);
        throw IoError(path.string() + ": out of memory in libpng");
    }
    struct ReadGuard {
        png_structp* png;
        png_infop* info;
        ~ReadGuard() { png_destroy_read_struct(png, info, nullptr); }
    } guard{&png, &info};
    if (setjmp(png_jmpbuf(png))) throw FormatError(path.string() + ": " + *what);
    // No picture the project reads is larger; a header that claims more is refused before
    // anything is allocated from it.
    constexpr uint32_t kMaxSide = 16384;
    png_set_user_limits(png, kMaxSide, kMaxSide);
    png_set_chunk_malloc_max(png, 64u << 20);
    png_init_io(png, f.get());
    png_set_sig_bytes(png, 8);
    png_read_info(png, info);
    png_set_strip_16(png);
    png_set_packing(png);
    png_set_palette_to_rgb(png);
    png_set_expand_gray_1_2_4_to_8(png);
    png_read_update_info(png, info);
    img->width = int(png_get_image_width(png, info));
    img->height = int(png_get_image_height(png, info));
    img->channels = int(png_get_channels(png, info));
    if (img->width <= 0 || img->height <= 0 || img->channels < 1 || img->channels > 4)
        throw FormatError(path.string() + ": a " + std::to_string(img->width) + "x" +
                          std::to_string(img->height) + "x" + std::to_string(img->channels) +
                          " PNG is not an image hairsr reads");
    img->pixels.resize(size_t(img->width) * img->height * img->channels);
    for (int y = 0; y < img->height; ++y) png_read_row(png, img->at(0, y), nullptr);
    return std::move(*img);
}

}  // namespace hairsr
