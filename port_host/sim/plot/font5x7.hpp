// A tiny built-in bitmap font for plot labels: 5×7 glyphs on a 6-pixel
// advance, for digits, upper- and lower-case letters, space and
// . - : + / ( ) [ ] _ % = , # ' < > (anything else draws as '?').
#pragma once
#include <string>

#include "port_host/sim/plot/png_writer.hpp"

namespace swarmsat::sim::plot {

inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 7;
inline constexpr int kGlyphAdvance = 6;

// True when the glyph at (col 0..4, row 0..6) is set.
bool glyph_pixel(char c, int col, int row);
// Draws text with its top-left corner at (x, y), each font pixel a
// scale × scale square. Returns the x after the last glyph.
int draw_text(Image& img, int x, int y, const std::string& text, Rgb color, int scale = 1);
// Text width in pixels at a scale (no trailing gap).
int text_width(const std::string& text, int scale = 1);

}  // namespace swarmsat::sim::plot
