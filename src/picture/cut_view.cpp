// The cut view: the tets with their centroid on the kept side of the cut plane, their set's
// boundary faces seen obliquely from the cut side, back-face culled, Lambert-shaded, back to front.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "picture/drawing.hpp"
#include "tetpress/face_pairs.hpp"

namespace tetpress::detail {

namespace {

// Face k of a positively oriented tet (opposite corner k), ordered so that its right-hand-rule
// normal points out of the tet (as in writers/boundary_faces.cpp).
constexpr int kOutwardFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

// An orthographic camera: screen right, screen up, and the unit vector towards the viewer.
struct Camera {
  Vec3 right;
  Vec3 up;
  Vec3 toward_viewer;
  Vec3 light;  // unit vector towards the light
};

// Looks down the cut axis from its positive side (where the cut faces point), pitched 25
// degrees towards screen-up and turned 30 degrees towards screen-right so the 3D shape reads;
// screen-up is z for x and y cuts, y for a z cut.
Camera oblique_camera(int cut_axis) {
  Vec3 base_toward{};
  base_toward[cut_axis] = 1.0;
  Vec3 base_up{};
  base_up[cut_axis == 2 ? 1 : 2] = 1.0;
  const Vec3 base_right = cross(base_up, base_toward);
  constexpr double kPitch = 25.0 * std::numbers::pi / 180.0;
  constexpr double kTurn = 30.0 * std::numbers::pi / 180.0;
  Camera camera;
  camera.toward_viewer =
      normalized(std::cos(kPitch) * std::cos(kTurn) * base_toward + std::sin(kPitch) * base_up +
                 std::cos(kPitch) * std::sin(kTurn) * base_right);
  camera.up = normalized(base_up - dot(base_up, camera.toward_viewer) * camera.toward_viewer);
  camera.right = cross(camera.up, camera.toward_viewer);
  // Near the cut plane's normal (so the cut reads in the key's colours), from the viewer's side
  // (so every face the viewer sees gets some direct light).
  camera.light = normalized(base_toward + 0.5 * base_up + 0.35 * base_right);
  return camera;
}

// A boundary face of the kept set that faces the viewer.
struct VisibleFace {
  std::array<int32_t, 3> corners;
  int32_t tet;
  double depth;  // along toward_viewer: larger is nearer
  double shade;  // Lambert factor, 1 on the cut plane
};

// Draws the three axes as short arrows from `origin`, projected like the mesh.
void draw_axis_triad(cairo_t* cr, const Camera& camera, double origin_x, double origin_y, double length,
                     double pixel_scale) {
  const Rgb ink{0.25, 0.25, 0.25};
  const Font label_font{12.0 * pixel_scale, true};
  cairo_set_line_width(cr, 1.4 * pixel_scale);
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 direction{};
    direction[axis] = 1.0;
    const double dx = dot(direction, camera.right) * length;
    const double dy = -dot(direction, camera.up) * length;
    set_colour(cr, ink);
    cairo_move_to(cr, origin_x, origin_y);
    cairo_line_to(cr, origin_x + dx, origin_y + dy);
    cairo_stroke(cr);
    const double tip = std::hypot(dx, dy);
    if (tip > 1e-9) {
      const double ux = dx / tip;
      const double uy = dy / tip;
      const double head = 5.0 * pixel_scale;
      cairo_move_to(cr, origin_x + dx, origin_y + dy);
      cairo_line_to(cr, origin_x + dx - head * ux - 0.5 * head * uy,
                    origin_y + dy - head * uy + 0.5 * head * ux);
      cairo_line_to(cr, origin_x + dx - head * ux + 0.5 * head * uy,
                    origin_y + dy - head * uy - 0.5 * head * ux);
      cairo_close_path(cr);
      cairo_fill(cr);
    }
    const double label_gap = 9.0 * pixel_scale;
    const double lx = tip > 1e-9 ? origin_x + dx + label_gap * dx / tip : origin_x + label_gap;
    const double ly = tip > 1e-9 ? origin_y + dy + label_gap * dy / tip : origin_y - label_gap;
    draw_text(cr, label_font, kAxisNames.substr(static_cast<std::size_t>(axis), 1), lx,
              ly + 4.0 * pixel_scale, Align::kCentre);
  }
}

}  // namespace

void draw_cut_view(cairo_t* cr, const Rect& panel, double pixel_scale, const TetMesh& mesh,
                   const PictureContent& content) {
  const std::size_t n_tets = mesh.tets.size();
  const int axis = content.cut_axis;
  const auto& points = mesh.vertices;
  const auto corner = [&](int32_t v) -> const Vec3& { return points[static_cast<std::size_t>(v)]; };

  std::vector<uint8_t> kept(n_tets, 0);
  int64_t n_kept = 0;
  for (std::size_t t = 0; t < n_tets; ++t) {
    const Tet& tet = mesh.tets[t];
    const double centroid =
        0.25 * (corner(tet[0])[axis] + corner(tet[1])[axis] + corner(tet[2])[axis] + corner(tet[3])[axis]);
    kept[t] = centroid <= content.cut_value ? 1 : 0;
    n_kept += kept[t];
  }

  const Camera camera = oblique_camera(axis);
  Vec3 cut_normal{};
  cut_normal[axis] = 1.0;
  constexpr double kAmbient = 0.45;
  const auto lambert = [&](const Vec3& unit_normal) {
    return kAmbient + (1.0 - kAmbient) * std::max(0.0, dot(unit_normal, camera.light));
  };
  const double cut_plane_lambert = lambert(cut_normal);

  std::vector<VisibleFace> faces;
  if (n_kept > 0) {
    const FacePairs pairs = face_pairs(mesh.tets, points.size());
    for (std::size_t t = 0; t < n_tets; ++t) {
      if (kept[t] == 0) continue;
      const Tet& tet = mesh.tets[t];
      for (int k = 0; k < 4; ++k) {
        const int32_t partner = pairs.partner[4 * t + static_cast<std::size_t>(k)];
        if (partner >= 0 && kept[static_cast<std::size_t>(partner) / 4] != 0) continue;
        const std::array<int32_t, 3> tri = {tet[static_cast<std::size_t>(kOutwardFace[k][0])],
                                            tet[static_cast<std::size_t>(kOutwardFace[k][1])],
                                            tet[static_cast<std::size_t>(kOutwardFace[k][2])]};
        const Vec3 area_vector = triangle_area_vector(corner(tri[0]), corner(tri[1]), corner(tri[2]));
        if (dot(area_vector, camera.toward_viewer) <= 0.0) continue;  // faces away from the viewer
        const Vec3 centre = (corner(tri[0]) + corner(tri[1]) + corner(tri[2])) / 3.0;
        faces.push_back({tri, static_cast<int32_t>(t), dot(centre, camera.toward_viewer),
                         std::min(1.0, lambert(normalized(area_vector)) / cut_plane_lambert)});
      }
    }
  }
  // Painter's algorithm: farthest first; ties in a fixed order.
  std::sort(faces.begin(), faces.end(), [](const VisibleFace& a, const VisibleFace& b) {
    return a.depth != b.depth ? a.depth < b.depth : a.tet != b.tet ? a.tet < b.tet : a.corners < b.corners;
  });

  // Caption above the view.
  const Rgb ink{0.2, 0.2, 0.2};
  const char axis_name = kAxisNames[static_cast<std::size_t>(axis)];
  const Font caption_font{13.0 * pixel_scale};
  set_colour(cr, ink);
  const std::string caption =
      fmt::format("Cut view: the {} tets with centroid {} \u2264 {}, seen from +{} (tilted)", grouped(n_kept),
                  axis_name, content.cut_value_text, axis_name);
  draw_text(cr, caption_font, fitted_text(caption_font, caption, panel.width), panel.x,
            panel.y + 14.0 * pixel_scale);
  const Rect view{panel.x, panel.y + 26.0 * pixel_scale, panel.width, panel.height - 26.0 * pixel_scale};

  if (faces.empty()) {
    draw_text(cr, Font{15.0 * pixel_scale},
              fmt::format("no tet has its centroid at {} \u2264 {}", axis_name, content.cut_value_text),
              view.x + 0.5 * view.width, view.y + 0.5 * view.height, Align::kCentre);
    return;
  }

  // Fit the projected faces into the view.
  double min_right = INFINITY, max_right = -INFINITY, min_up = INFINITY, max_up = -INFINITY;
  for (const VisibleFace& face : faces) {
    for (const int32_t v : face.corners) {
      const double r = dot(corner(v), camera.right);
      const double u = dot(corner(v), camera.up);
      min_right = std::min(min_right, r);
      max_right = std::max(max_right, r);
      min_up = std::min(min_up, u);
      max_up = std::max(max_up, u);
    }
  }
  const double padding = 12.0 * pixel_scale;
  const double span_right = std::max(max_right - min_right, 1e-300);
  const double span_up = std::max(max_up - min_up, 1e-300);
  const double zoom =
      std::min((view.width - 2 * padding) / span_right, (view.height - 2 * padding) / span_up);
  const double centre_x = view.x + 0.5 * view.width;
  const double centre_y = view.y + 0.5 * view.height;
  const double mid_right = 0.5 * (min_right + max_right);
  const double mid_up = 0.5 * (min_up + max_up);
  const auto screen = [&](int32_t v) {
    return std::array<double, 2>{centre_x + zoom * (dot(corner(v), camera.right) - mid_right),
                                 centre_y - zoom * (dot(corner(v), camera.up) - mid_up)};
  };

  // Edges fade as the faces get small on screen, so a dense mesh stays a tinted surface rather
  // than a grey wash: full strength from about 8 px, a faint trace below 2 px.
  std::vector<double> edge_pixels;
  const std::size_t sample_step = std::max<std::size_t>(1, faces.size() / 4096);
  for (std::size_t i = 0; i < faces.size(); i += sample_step) {
    const auto a = screen(faces[i].corners[0]);
    const auto b = screen(faces[i].corners[1]);
    edge_pixels.push_back(std::hypot(a[0] - b[0], a[1] - b[1]));
  }
  std::nth_element(edge_pixels.begin(),
                   edge_pixels.begin() + static_cast<std::ptrdiff_t>(edge_pixels.size() / 2),
                   edge_pixels.end());
  const double median_edge_pixels = edge_pixels[edge_pixels.size() / 2];
  const double edge_strength = std::clamp((median_edge_pixels - 1.5) / 6.5, 0.12, 1.0);
  const double edge_darkening = 1.0 - 0.55 * edge_strength;

  cairo_save(cr);
  cairo_rectangle(cr, view.x, view.y, view.width, view.height);
  cairo_clip(cr);
  cairo_set_line_width(cr, 0.5 * pixel_scale);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (const VisibleFace& face : faces) {
    const auto a = screen(face.corners[0]);
    const auto b = screen(face.corners[1]);
    const auto c = screen(face.corners[2]);
    cairo_move_to(cr, a[0], a[1]);
    cairo_line_to(cr, b[0], b[1]);
    cairo_line_to(cr, c[0], c[1]);
    cairo_close_path(cr);
    const Rgb fill = scaled(content.tet_colour[static_cast<std::size_t>(face.tet)], face.shade);
    set_colour(cr, fill);
    cairo_fill_preserve(cr);
    set_colour(cr, scaled(fill, edge_darkening));
    cairo_stroke(cr);
  }
  cairo_restore(cr);

  const double triad = 34.0 * pixel_scale;
  draw_axis_triad(cr, camera, view.x + triad + 8.0 * pixel_scale, view.bottom() - triad - 6.0 * pixel_scale,
                  triad, pixel_scale);
}

}  // namespace tetpress::detail
