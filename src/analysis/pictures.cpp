#include "analysis/pictures.h"

#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace tiltbox {
namespace {

struct Rgb {
  double r, g, b;
};

// Viridis at five stops, interpolated linearly: perceptually ordered, readable in grey.
Rgb viridis(double t) {
  static constexpr std::array<Rgb, 5> stops{{{0.267, 0.005, 0.329},
                                             {0.230, 0.322, 0.546},
                                             {0.128, 0.567, 0.551},
                                             {0.369, 0.789, 0.383},
                                             {0.993, 0.906, 0.144}}};
  t = std::clamp(t, 0.0, 1.0) * 4.0;
  const auto k = std::min<std::size_t>(3, static_cast<std::size_t>(t));
  const double f = t - static_cast<double>(k);
  const Rgb& a = stops[k];
  const Rgb& b = stops[k + 1];
  return {a.r + f * (b.r - a.r), a.g + f * (b.g - a.g), a.b + f * (b.b - a.b)};
}

// An image being drawn; saved (or refused) by save().
class Canvas {
 public:
  Canvas(int width, int height)
      : surface_(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height)), cr_(cairo_create(surface_)) {
    cairo_set_source_rgb(cr_, 1, 1, 1);
    cairo_paint(cr_);
    cairo_select_font_face(cr_, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  }
  ~Canvas() {
    cairo_destroy(cr_);
    cairo_surface_destroy(surface_);
  }
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;
  cairo_t* cr() { return cr_; }

  void text(double x, double y, const std::string& s, double size, double align = 0.0, double angle = 0.0) {
    cairo_save(cr_);
    cairo_set_source_rgb(cr_, 0, 0, 0);
    cairo_set_font_size(cr_, size);
    cairo_text_extents_t e;
    cairo_text_extents(cr_, s.c_str(), &e);
    cairo_translate(cr_, x, y);
    cairo_rotate(cr_, angle);
    cairo_move_to(cr_, -align * e.x_advance, 0.0);
    cairo_show_text(cr_, s.c_str());
    cairo_restore(cr_);
  }
  void save(const std::string& path) {
    cairo_surface_flush(surface_);
    if (cairo_surface_write_to_png(surface_, path.c_str()) != CAIRO_STATUS_SUCCESS) {
      throw std::runtime_error("cannot write picture " + path);
    }
  }

 private:
  cairo_surface_t* surface_;
  cairo_t* cr_;
};

std::string format(double v, int decimals) {
  if (std::abs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0.0;  // no "-0"
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

double nice_step(double range) {
  const double raw = range / 5.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10.0 * p;
}

int decimals_for(double step) { return std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9))); }

// A data-to-pixel mapping with its frame, ticks and labels.
struct Axes {
  double x0, x1, y0, y1;      // data range
  double left, right, top, bottom;  // pixels
  double px(double x) const { return left + (x - x0) / (x1 - x0) * (right - left); }
  double py(double y) const { return bottom - (y - y0) / (y1 - y0) * (bottom - top); }

  void draw(Canvas& c, const std::string& x_label, const std::string& y_label) const {
    cairo_t* cr = c.cr();
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1.5);
    cairo_rectangle(cr, left, top, right - left, bottom - top);
    cairo_stroke(cr);
    const double sx = nice_step(x1 - x0), sy = nice_step(y1 - y0);
    cairo_set_line_width(cr, 1.0);
    for (double x = std::ceil(x0 / sx - 1e-9) * sx; x <= x1 + 1e-9 * sx; x += sx) {
      cairo_move_to(cr, px(x), bottom);
      cairo_line_to(cr, px(x), bottom + 6);
      cairo_stroke(cr);
      c.text(px(x), bottom + 24, format(x, decimals_for(sx)), 16, 0.5);
    }
    for (double y = std::ceil(y0 / sy - 1e-9) * sy; y <= y1 + 1e-9 * sy; y += sy) {
      cairo_move_to(cr, left - 6, py(y));
      cairo_line_to(cr, left, py(y));
      cairo_stroke(cr);
      c.text(left - 10, py(y) + 5, format(y, decimals_for(sy)), 16, 1.0);
    }
    c.text(0.5 * (left + right), bottom + 52, x_label, 18, 0.5);
    c.text(left - 70, 0.5 * (top + bottom), y_label, 18, 0.5, -kPi / 2.0);
  }

  /// Strokes the line through (x[k], y[k]) in the current colour and width.
  void polyline(cairo_t* cr, const std::vector<double>& x, const std::vector<double>& y) const {
    for (std::size_t k = 0; k < x.size(); ++k) {
      if (k == 0) {
        cairo_move_to(cr, px(x[k]), py(y[k]));
      } else {
        cairo_line_to(cr, px(x[k]), py(y[k]));
      }
    }
    cairo_stroke(cr);
  }
};

void colour_bar(Canvas& c, double x, double y, double w, double h, const std::string& lo, const std::string& hi) {
  cairo_t* cr = c.cr();
  const int steps = 100;
  for (int k = 0; k < steps; ++k) {
    const Rgb col = viridis((k + 0.5) / steps);
    cairo_set_source_rgb(cr, col.r, col.g, col.b);
    cairo_rectangle(cr, x + w * k / steps, y, w / steps + 0.5, h);
    cairo_fill(cr);
  }
  c.text(x, y + h + 20, lo, 15, 0.5);
  c.text(x + w, y + h + 20, hi, 15, 0.5);
}

}  // namespace

void draw_displacement_field(const std::string& path, const std::string& title, const DiscSnapshot& now,
                             const DiscSnapshot& start, const BoxOutline& box, const SurfaceLine& surface,
                             const SlipSurface* slip) {
  const double scale = 2000.0;  // px per m
  const double margin = 40.0, top = 90.0;
  const int width = static_cast<int>(box.length * scale + 2 * margin);
  const int height = static_cast<int>(box.height * scale + top + margin);
  Canvas c(width, height);
  cairo_t* cr = c.cr();
  auto px = [&](const Vec2& p) { return std::pair{margin + p.x() * scale, top + (box.height - p.y()) * scale}; };

  // Colour scale: up to the 98th percentile, so a few flying discs do not wash out the slide.
  std::vector<double> moved;
  for (std::size_t i = 0; i < now.size(); ++i) {
    if (now.active[i] && !now.fixed[i]) moved.push_back((now.position[i] - start.position[i]).norm());
  }
  double top_value = 1e-6;
  if (!moved.empty()) {
    std::vector<double> sorted = moved;
    const auto k = static_cast<std::size_t>(0.98 * static_cast<double>(sorted.size() - 1));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(k), sorted.end());
    top_value = std::max(sorted[k], 1e-6);
  }
  for (std::size_t i = 0; i < now.size(); ++i) {
    if (!now.active[i]) continue;
    const auto [x, y] = px(now.position[i]);
    if (now.fixed[i]) {
      cairo_set_source_rgb(cr, 0.55, 0.55, 0.55);
    } else {
      const Rgb col = viridis((now.position[i] - start.position[i]).norm() / top_value);
      cairo_set_source_rgb(cr, col.r, col.g, col.b);
    }
    cairo_arc(cr, x, y, std::max(0.8, now.radius[i] * scale), 0.0, 2.0 * kPi);
    cairo_fill(cr);
  }
  // The settled surface (dashed) and the box.
  cairo_set_source_rgb(cr, 0.8, 0.1, 0.1);
  cairo_set_line_width(cr, 1.5);
  const double dash = 8.0;
  cairo_set_dash(cr, &dash, 1, 0.0);
  auto [sx0, sy0] = px(Vec2(0.0, surface.height_at(0.0)));
  auto [sx1, sy1] = px(Vec2(box.length, surface.height_at(box.length)));
  cairo_move_to(cr, sx0, sy0);
  cairo_line_to(cr, sx1, sy1);
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0.0);
  if (slip && !slip->profile.empty()) {  // base of the moving mass
    const double a = deg_to_rad(surface.inclination_deg);
    const Vec2 up(std::cos(a), std::sin(a)), out(-std::sin(a), std::cos(a));
    const Vec2 origin(0.0, surface.height_at_toe);
    cairo_set_source_rgb(cr, 0.9, 0.2, 0.1);
    for (const auto& p : slip->profile) {
      const auto [x, y] = px(origin + p.along_m * up - p.depth_m * out);
      cairo_arc(cr, x, y, 5.0, 0.0, 2.0 * kPi);
      cairo_fill(cr);
    }
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 2.0);
  auto [bx0, by0] = px(Vec2(0.0, 0.0));
  auto [bx1, by1] = px(Vec2(box.length, box.height));
  cairo_move_to(cr, bx0, by0);
  cairo_line_to(cr, bx1, by0);
  cairo_line_to(cr, bx1, by1);
  cairo_stroke(cr);
  c.text(margin, 30, title, 22);
  colour_bar(c, margin + 20, 60, 300, 14, "0", format(top_value, top_value < 0.01 ? 4 : 3));
  c.text(margin + 340, 74, "displacement since tilting began (m); red dots: base of the slide", 16);
  c.save(path);
}

void draw_rose(const std::string& path, const std::string& title, const Fabric& fabric, double sigma1_to_surface_deg) {
  const int size = 800;
  Canvas c(size, size);
  cairo_t* cr = c.cr();
  const double cx = size / 2.0, cy = size / 2.0 + 20.0, radius = 300.0;
  double max_count = 0.0;
  for (double v : fabric.alpha_counts) max_count = std::max(max_count, v);
  if (max_count <= 0.0) max_count = 1.0;
  cairo_set_line_width(cr, 1.0);
  for (int ring = 1; ring <= 4; ++ring) {
    cairo_set_source_rgb(cr, 0.8, 0.8, 0.8);
    cairo_arc(cr, cx, cy, radius * ring / 4.0, 0.0, 2.0 * kPi);
    cairo_stroke(cr);
  }
  // Each bin twice (a normal and its opposite); angles counter-clockwise from the surface
  // direction, drawn horizontally to the right.
  for (std::size_t b = 0; b < fabric.alpha_counts.size(); ++b) {
    const double r = radius * fabric.alpha_counts[b] / max_count;
    for (double turn : {0.0, 180.0}) {
      const double a0 = deg_to_rad(turn + static_cast<double>(b) * fabric.bin_deg);
      const double a1 = a0 + deg_to_rad(fabric.bin_deg);
      cairo_move_to(cr, cx, cy);
      cairo_arc_negative(cr, cx, cy, r, -a0, -a1);
      cairo_close_path(cr);
      cairo_set_source_rgb(cr, 0.25, 0.45, 0.75);
      cairo_fill_preserve(cr);
      cairo_set_source_rgb(cr, 0.1, 0.2, 0.4);
      cairo_stroke(cr);
    }
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_move_to(cr, cx - radius - 20, cy);
  cairo_line_to(cr, cx + radius + 20, cy);
  cairo_stroke(cr);
  c.text(cx + radius + 25, cy + 5, "surface", 16);
  const double s = deg_to_rad(sigma1_to_surface_deg);
  cairo_set_source_rgb(cr, 0.85, 0.15, 0.1);
  cairo_set_line_width(cr, 3.0);
  cairo_move_to(cr, cx - (radius + 20) * std::cos(s), cy + (radius + 20) * std::sin(s));
  cairo_line_to(cr, cx + (radius + 20) * std::cos(s), cy - (radius + 20) * std::sin(s));
  cairo_stroke(cr);
  c.text(cx + (radius + 25) * std::cos(s), cy - (radius + 25) * std::sin(s),
         "sigma1 (" + format(sigma1_to_surface_deg, 1) + " deg)", 16);
  c.text(20, 36, title, 20);
  c.text(20, size - 20, "M(alpha): contact normals by direction from the slope surface; outer ring = " +
                            format(max_count, 0) + " contacts",
         15);
  c.save(path);
}

void draw_theta_histograms(const std::string& path, const std::string& title, const std::string& y_label,
                           double bin_deg, const std::vector<LabelledHistogram>& series) {
  Canvas c(1000, 650);
  double y_max = 0.0;
  for (const auto& s : series) {
    for (double v : s.values) y_max = std::max(y_max, v);
  }
  const Axes ax{-90.0, 90.0, 0.0, y_max > 0.0 ? 1.1 * y_max : 1.0, 110.0, 960.0, 70.0, 560.0};
  ax.draw(c, "contact angle theta to the plane parallel to the surface (deg)", y_label);
  static constexpr std::array<Rgb, 4> colours{{{0.1, 0.3, 0.7}, {0.85, 0.3, 0.1}, {0.1, 0.6, 0.3}, {0.5, 0.2, 0.6}}};
  cairo_t* cr = c.cr();
  for (std::size_t k = 0; k < series.size(); ++k) {
    const Rgb& col = colours[k % colours.size()];
    cairo_set_source_rgb(cr, col.r, col.g, col.b);
    cairo_set_line_width(cr, 2.5);
    std::vector<double> centres(series[k].values.size());
    for (std::size_t b = 0; b < centres.size(); ++b) centres[b] = -90.0 + (static_cast<double>(b) + 0.5) * bin_deg;
    ax.polyline(cr, centres, series[k].values);
    // Legend in a row between the title and the frame, clear of the curves.
    const double x = 110.0 + 290.0 * static_cast<double>(k);
    cairo_rectangle(cr, x, 56, 24, 4);
    cairo_fill(cr);
    c.text(x + 32, 63, series[k].label, 16);
  }
  c.text(110, 34, title, 20);
  c.save(path);
}

void draw_curve(const std::string& path, const std::string& title, const std::string& x_label,
                const std::string& y_label, const std::vector<double>& x, const std::vector<double>& y,
                std::optional<double> x_marker, std::optional<double> y_line) {
  Canvas c(1000, 650);
  if (x.empty()) {
    c.text(100, 100, title + ": no data", 20);
    c.save(path);
    return;
  }
  const auto [xmin, xmax] = std::minmax_element(x.begin(), x.end());
  double y_max = *std::max_element(y.begin(), y.end());
  if (y_line) y_max = std::max(y_max, *y_line);
  const Axes ax{*xmin, *xmax > *xmin ? *xmax : *xmin + 1.0, 0.0, y_max > 0.0 ? 1.1 * y_max : 1.0,
                120.0, 960.0, 70.0, 560.0};
  ax.draw(c, x_label, y_label);
  cairo_t* cr = c.cr();
  cairo_set_source_rgb(cr, 0.1, 0.3, 0.7);
  cairo_set_line_width(cr, 2.0);
  ax.polyline(cr, x, y);
  if (y_line) {
    cairo_set_source_rgb(cr, 0.5, 0.5, 0.5);
    const double dash = 6.0;
    cairo_set_dash(cr, &dash, 1, 0.0);
    cairo_move_to(cr, ax.left, ax.py(*y_line));
    cairo_line_to(cr, ax.right, ax.py(*y_line));
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
  }
  if (x_marker) {
    cairo_set_source_rgb(cr, 0.85, 0.15, 0.1);
    cairo_move_to(cr, ax.px(*x_marker), ax.top);
    cairo_line_to(cr, ax.px(*x_marker), ax.bottom);
    cairo_stroke(cr);
    c.text(ax.px(*x_marker) + 6, ax.top + 20, "failure " + format(*x_marker, 2) + " deg", 16);
  }
  c.text(120, 40, title, 20);
  c.save(path);
}

void draw_stress_cells(const std::string& path, const std::string& title, const std::vector<CellMeasure>& cells,
                       const SurfaceLine& surface, const BoxOutline& box) {
  // The cells are thin (9 mm deep, 100 mm long): draw them in the surface's own frame,
  // along-slope horizontally, depth stretched by `exaggeration`.
  if (cells.empty()) throw std::runtime_error("no cells to draw for " + path);
  const double along0 = cells.front().cell.along0, along1 = cells.back().cell.along1;
  double depth1 = 0.0;
  for (const auto& m : cells) depth1 = std::max(depth1, m.cell.depth1);
  const double x_scale = 1500.0 / (along1 - along0), exaggeration = 4.0, y_scale = x_scale * exaggeration;
  const double left = 60.0, top = 100.0;
  const int width = static_cast<int>(left * 2 + (along1 - along0) * x_scale);
  const int height = static_cast<int>(top + depth1 * y_scale + 80);
  Canvas c(width, height);
  cairo_t* cr = c.cr();
  const double phi_lo = 0.0, phi_hi = 40.0;
  double s_max = 0.0;
  for (const auto& m : cells) s_max = std::max(s_max, std::abs(m.stress.sigma1));
  if (s_max <= 0.0) s_max = 1.0;
  for (const auto& m : cells) {
    const double x0 = left + (m.cell.along0 - along0) * x_scale, x1 = left + (m.cell.along1 - along0) * x_scale;
    const double y0 = top + m.cell.depth0 * y_scale, y1 = top + m.cell.depth1 * y_scale;
    if (m.mobilized_friction_deg) {
      const Rgb col = viridis((*m.mobilized_friction_deg - phi_lo) / (phi_hi - phi_lo));
      cairo_set_source_rgb(cr, col.r, col.g, col.b);
    } else {
      cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    }
    cairo_rectangle(cr, x0, y0, x1 - x0, y1 - y0);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
    // Principal axes in true angles (the depth stretch applies to the cells, not the axes).
    const double cxp = 0.5 * (x0 + x1), cyp = 0.5 * (y0 + y1), half = 0.45 * (y1 - y0) * 2.0;
    for (int k = 0; k < 2; ++k) {
      const double angle = deg_to_rad(m.sigma1_to_surface_deg + (k ? 90.0 : 0.0));
      const double mag = std::abs(k ? m.stress.sigma2 : m.stress.sigma1) / s_max;
      const double len = half * std::max(0.05, mag);
      cairo_set_source_rgb(cr, k ? 0.2 : 0.9, k ? 0.6 : 0.1, k ? 0.9 : 0.1);
      cairo_set_line_width(cr, k ? 2.0 : 3.0);
      cairo_move_to(cr, cxp - len * std::cos(angle), cyp + len * std::sin(angle));
      cairo_line_to(cr, cxp + len * std::cos(angle), cyp - len * std::sin(angle));
      cairo_stroke(cr);
    }
    // The greatest extension since the state analysed before (strain.h), dashed, one length:
    // the direction the soil-nail literature puts a nail along.
    if (m.strain_increment && m.strain_increment->shear_strain() > 0.0) {
      const double angle = deg_to_rad(m.strain_increment->extension_to_surface_deg);
      const double dashes[] = {4.0, 3.0};
      cairo_set_dash(cr, dashes, 2, 0.0);
      cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
      cairo_set_line_width(cr, 1.5);
      const double len = 0.5 * half;  // inside the cell at any angle
      cairo_move_to(cr, cxp - len * std::cos(angle), cyp + len * std::sin(angle));
      cairo_line_to(cr, cxp + len * std::cos(angle), cyp - len * std::sin(angle));
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0.0);
    }
    if (m.mobilized_friction_deg && m.cell.depth1 - m.cell.depth0 > 0.0) {
      c.text(x0 + 4, y1 - 4, format(*m.mobilized_friction_deg, 1), 12);
    }
  }
  c.text(left, 30, title, 20);
  colour_bar(c, left + 20, 60, 300, 14, format(phi_lo, 0), format(phi_hi, 0));
  c.text(left + 340, 74,
         "mobilized friction (eq. 13, 0-40 deg); red: sigma1, blue: sigma2, dashed: greatest extension since the "
         "state before (true angles); depth x" +
             format(exaggeration, 0) + "; slope " + format(surface.inclination_deg, 1) + " deg, box " +
             format(box.length, 2) + " m",
         15);
  c.save(path);
}

}  // namespace tiltbox
