// SPDX-License-Identifier: GPL-3.0-or-later
// Tests of the built-in bitmap font: glyph table sanity, text metrics, text drawn inside its box.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "core/render/bitmap_font.h"
#include "render_test_util.h"

namespace hairsr {
namespace {

std::string bitmapOf(char c) {
    std::string s;
    for (int r = 0; r < kGlyphHeight; ++r)
        for (int k = 0; k < kGlyphWidth; ++k) s += glyphPixel(c, k, r) ? '#' : '.';
    return s;
}

TEST(BitmapFont, EveryPrintableGlyphIsDistinctAndNonEmpty) {
    std::set<std::string> seen;
    for (int c = 33; c <= 126; ++c) {
        const std::string b = bitmapOf(char(c));
        EXPECT_NE(b.find('#'), std::string::npos) << "glyph '" << char(c) << "' is empty";
        EXPECT_TRUE(seen.insert(b).second) << "glyph '" << char(c) << "' duplicates another";
    }
    EXPECT_EQ(bitmapOf(' ').find('#'), std::string::npos);
    // Outside printable ASCII draws as '?'; outside the cell nothing is set.
    EXPECT_EQ(bitmapOf('\x01'), bitmapOf('?'));
    EXPECT_EQ(bitmapOf(char(200)), bitmapOf('?'));
    EXPECT_FALSE(glyphPixel('H', -1, 0));
    EXPECT_FALSE(glyphPixel('H', kGlyphWidth, 0));
    EXPECT_FALSE(glyphPixel('H', 0, kGlyphHeight));
}

TEST(BitmapFont, DescendersOnlyWhereExpected) {
    for (int c = 33; c <= 126; ++c) {
        bool desc = false;
        for (int k = 0; k < kGlyphWidth; ++k)
            desc = desc || glyphPixel(char(c), k, kGlyphAscent) || glyphPixel(char(c), k, kGlyphAscent + 1);
        const bool expected = std::string("gjpqy,;").find(char(c)) != std::string::npos;
        EXPECT_EQ(desc, expected) << "glyph '" << char(c) << "'";
    }
}

TEST(BitmapFont, Metrics) {
    EXPECT_EQ(textWidth(""), 0);
    EXPECT_EQ(textHeight(""), 0);
    EXPECT_EQ(textWidth("A"), kGlyphWidth);
    EXPECT_EQ(textWidth("ab", 2), (2 * kGlyphAdvance - 1) * 2);
    EXPECT_EQ(textWidth("abc\nd"), textWidth("abc"));
    EXPECT_EQ(textHeight("x", 3), kGlyphHeight * 3);
    EXPECT_EQ(textHeight("x\ny"), kGlyphHeight + kLineAdvance);
    EXPECT_EQ(textWidth("ab", 0), textWidth("ab", 1));  // scale clamps to 1
}

TEST(BitmapFont, TextStaysInItsBox) {
    const Rgb bg{0, 0, 0}, ink{255, 255, 255};
    for (int scale : {1, 3}) {
        Image8 im(220, 60, 3, 0);
        Canvas c(im);
        const std::string text = "frame 12,gy";
        const int x = 7, y = 9;
        drawText(c, x, y, text, ink, scale);
        const int w = textWidth(text, scale), h = textHeight(text, scale);
        ASSERT_LE(x + w, im.width);
        const size_t inside = test::countPixels(im, [&](int px, int py, Rgb v) {
            return v == ink && px >= x && px < x + w && py >= y && py < y + h;
        });
        EXPECT_GT(inside, size_t(20 * scale * scale));
        EXPECT_EQ(test::countNot(im, bg), inside) << "ink outside the text box, scale " << scale;
        // Touches all four sides of its box (first column of 'f', top of 'f', descender of 'g').
        bool left = false, top = false, bottom = false;
        for (int py = y; py < y + h; ++py) left = left || test::pixel(im, x, py) == ink;
        for (int px = x; px < x + w; ++px) {
            top = top || test::pixel(im, px, y) == ink;
            bottom = bottom || test::pixel(im, px, y + h - 1) == ink;
        }
        EXPECT_TRUE(left && top && bottom);
    }
}

TEST(BitmapFont, VerticalTextIsTheRotatedBox) {
    Image8 im(40, 80, 3, 0);
    Canvas c(im);
    const std::string text = "loss";
    drawTextVertical(c, 5, 6, text, {255, 0, 0}, 2);
    const int w = textHeight(text, 2), h = textWidth(text, 2);  // rotated
    const size_t inside = test::countPixels(im, [&](int px, int py, Rgb v) {
        return v != Rgb{0, 0, 0} && px >= 5 && px < 5 + w && py >= 6 && py < 6 + h;
    });
    EXPECT_GT(inside, 0u);
    EXPECT_EQ(test::countNot(im, {0, 0, 0}), inside);
}

TEST(BitmapFont, ClippedAtTheImageEdge) {
    Image8 im(10, 5, 4, 0);
    Canvas c(im);
    drawText(c, -3, -2, "WWWW", {9, 9, 9}, 2);  // mostly outside: must not write out of bounds
    drawText(c, 8, 3, "WWWW", {9, 9, 9}, 2);
    EXPECT_GT(test::countNot(im, {0, 0, 0}), 0u);
    // RGBA pixels that were drawn on are opaque.
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x)
            if (im.at(x, y)[0] == 9) EXPECT_EQ(im.at(x, y)[3], 255);
}

}  // namespace
}  // namespace hairsr
