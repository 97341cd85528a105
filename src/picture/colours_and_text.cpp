// The picture's colours (a qualitative region palette, a sequential min-dihedral map) and its
// text in cairo's sans-serif face (UTF-8 checked, measured, anchored, shortened to fit).
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>

#include "picture/drawing.hpp"

namespace tetpress::detail {

namespace {

constexpr Rgb from_hex(uint32_t hex) {
  return {static_cast<double>((hex >> 16) & 0xff) / 255.0, static_cast<double>((hex >> 8) & 0xff) / 255.0,
          static_cast<double>(hex & 0xff) / 255.0};
}

// Tableau 10, then the light companions of Tableau 20.
constexpr std::array<uint32_t, 20> kRegionPalette = {
    0x4E79A7, 0xF28E2B, 0xE15759, 0x76B7B2, 0x59A14F, 0xEDC948, 0xB07AA1, 0xFF9DA7, 0x9C755F, 0xBAB0AC,
    0xA0CBE8, 0xFFBE7D, 0xFF9D9A, 0x499894, 0x8CD17D, 0xB6992D, 0xD4A6C8, 0xD37295, 0xD7B5A6, 0x79706E};

struct ColourStop {
  double degrees;
  Rgb colour;
};

// Dark red for slivers, orange and gold for poor tets, green to blue for good ones; no stop is
// pale, so the bulk of a mesh stays visible on white.
constexpr std::array<ColourStop, 8> kMinDihedralStops = {{
    {0.0, {0.45, 0.00, 0.08}},
    {10.0, {0.80, 0.10, 0.12}},
    {20.0, {0.96, 0.45, 0.16}},
    {30.0, {0.95, 0.75, 0.22}},
    {40.0, {0.58, 0.78, 0.33}},
    {50.0, {0.22, 0.66, 0.56}},
    {60.0, {0.19, 0.46, 0.74}},
    {70.0, {0.24, 0.25, 0.58}},
}};

// The length in bytes of the valid UTF-8 sequence at s[i], or 0 when it is not valid.
std::size_t utf8_sequence_length(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) {
    return i + k < s.size() ? static_cast<unsigned char>(s[i + k]) : 0u;
  };
  const auto continuation = [&](std::size_t k, unsigned lo = 0x80, unsigned hi = 0xBF) {
    const unsigned b = byte(k);
    return b >= lo && b <= hi;
  };
  const unsigned lead = byte(0);
  if (lead < 0x80) return 1;
  if (lead >= 0xC2 && lead <= 0xDF) return continuation(1) ? 2 : 0;
  if (lead >= 0xE0 && lead <= 0xEF) {
    const unsigned lo = lead == 0xE0 ? 0xA0 : 0x80;
    const unsigned hi = lead == 0xED ? 0x9F : 0xBF;
    return continuation(1, lo, hi) && continuation(2) ? 3 : 0;
  }
  if (lead >= 0xF0 && lead <= 0xF4) {
    const unsigned lo = lead == 0xF0 ? 0x90 : 0x80;
    const unsigned hi = lead == 0xF4 ? 0x8F : 0xBF;
    return continuation(1, lo, hi) && continuation(2) && continuation(3) ? 4 : 0;
  }
  return 0;
}

// The code points of `text`: bad UTF-8 bytes become '?', control characters ' '.
std::u32string code_points(std::string_view text) {
  std::u32string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t length = utf8_sequence_length(text, i);
    const auto byte = [&](std::size_t k) {
      return static_cast<char32_t>(static_cast<unsigned char>(text[i + k]));
    };
    char32_t c = U'?';
    if (length == 1) {
      c = byte(0) < 0x20 || byte(0) == 0x7F ? U' ' : byte(0);
    } else if (length == 2) {
      c = ((byte(0) & 0x1F) << 6) | (byte(1) & 0x3F);
    } else if (length == 3) {
      c = ((byte(0) & 0x0F) << 12) | ((byte(1) & 0x3F) << 6) | (byte(2) & 0x3F);
    } else if (length == 4) {
      c = ((byte(0) & 0x07) << 18) | ((byte(1) & 0x3F) << 12) | ((byte(2) & 0x3F) << 6) | (byte(3) & 0x3F);
    }
    out.push_back(c);
    i += std::max<std::size_t>(length, 1);
  }
  return out;
}

// The UTF-8 text of `points`.
std::string utf8(const std::u32string& points) {
  std::string out;
  for (const char32_t c : points) {
    if (c < 0x80) {
      out.push_back(static_cast<char>(c));
    } else if (c < 0x800) {
      out.push_back(static_cast<char>(0xC0 | (c >> 6)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
    } else if (c < 0x10000) {
      out.push_back(static_cast<char>(0xE0 | (c >> 12)));
      out.push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
    } else {
      out.push_back(static_cast<char>(0xF0 | (c >> 18)));
      out.push_back(static_cast<char>(0x80 | ((c >> 12) & 0x3F)));
      out.push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
    }
  }
  return out;
}

void select_font(cairo_t* cr, const Font& font) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         font.bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, font.size);
}

// The advance width of valid UTF-8 `text` in `font`, measured on `cr`.
double width_on(cairo_t* cr, const Font& font, const std::string& text) {
  select_font(cr, font);
  cairo_text_extents_t extents{};
  cairo_text_extents(cr, text.c_str(), &extents);
  return extents.x_advance;
}

// Measures on a scratch context (the text functions need no surface of the caller's).
double width_of(const Font& font, const std::u32string& points) {
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1);
  cairo_t* cr = cairo_create(surface);
  const double width = width_on(cr, font, utf8(points));
  cairo_destroy(cr);
  cairo_surface_destroy(surface);
  return width;
}

}  // namespace

Rgb region_colour(std::size_t rank) {
  return from_hex(kRegionPalette[rank % kRegionPalette.size()]);
}

Rgb min_dihedral_colour(double degrees) {
  if (!(degrees > kMinDihedralStops.front().degrees)) return kMinDihedralStops.front().colour;
  for (std::size_t i = 1; i < kMinDihedralStops.size(); ++i) {
    const ColourStop& below = kMinDihedralStops[i - 1];
    const ColourStop& above = kMinDihedralStops[i];
    if (degrees <= above.degrees) {
      const double t = (degrees - below.degrees) / (above.degrees - below.degrees);
      return {below.colour.r + t * (above.colour.r - below.colour.r),
              below.colour.g + t * (above.colour.g - below.colour.g),
              below.colour.b + t * (above.colour.b - below.colour.b)};
    }
  }
  return kMinDihedralStops.back().colour;
}

Rgb scaled(const Rgb& colour, double factor) {
  return {std::clamp(colour.r * factor, 0.0, 1.0), std::clamp(colour.g * factor, 0.0, 1.0),
          std::clamp(colour.b * factor, 0.0, 1.0)};
}

void set_colour(cairo_t* cr, const Rgb& colour, double alpha) {
  if (alpha >= 1.0) {
    cairo_set_source_rgb(cr, colour.r, colour.g, colour.b);
  } else {
    cairo_set_source_rgba(cr, colour.r, colour.g, colour.b, alpha);
  }
}

double text_width(const Font& font, std::string_view text) {
  return width_of(font, code_points(text));
}

void draw_text(cairo_t* cr, const Font& font, std::string_view text, double x, double baseline_y,
               Align align) {
  const std::string valid = utf8(code_points(text));  // cairo refuses bad UTF-8
  double pen = x;
  if (align != Align::kLeft) {
    const double width = width_on(cr, font, valid);
    pen -= align == Align::kCentre ? 0.5 * width : width;
  }
  select_font(cr, font);
  cairo_new_path(cr);
  cairo_move_to(cr, pen, baseline_y);
  cairo_show_text(cr, valid.c_str());
  cairo_new_path(cr);
}

std::string fitted_text(const Font& font, std::string_view text, double max_width) {
  std::u32string points = code_points(text);
  if (width_of(font, points) <= max_width) return utf8(points);
  while (!points.empty()) {
    points.pop_back();
    std::u32string candidate = points + U"\u2026";
    if (width_of(font, candidate) <= max_width) return utf8(candidate);
  }
  return std::string();
}

std::string grouped(int64_t value) {
  const std::string digits = std::to_string(value < 0 ? -value : value);
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out.push_back(',');
    out.push_back(digits[i]);
  }
  return value < 0 ? "-" + out : out;
}

}  // namespace tetpress::detail
