#include "synth/render/procedural_texture.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

namespace sppnet::synth::render {

namespace {

// Drawing in metres on a texture whose row 0 is the surface's top (t = 1).
struct Canvas {
  cv::Mat img;  // CV_8UC3, R G B
  double ppm;   // texels per metre
  cv::RNG rng;

  double width_m() const { return img.cols / ppm; }
  double height_m() const { return img.rows / ppm; }
  cv::Point px(double x_m, double y_m) const { return {int(std::lround(x_m * ppm)), int(std::lround(y_m * ppm))}; }
  int len(double m) const { return std::max(1, int(std::lround(m * ppm))); }
  double uniform(double lo, double hi) { return rng.uniform(lo, hi); }
  int uniform_int(int lo, int hi_inclusive) { return rng.uniform(lo, hi_inclusive + 1); }
  bool chance(double p) { return rng.uniform(0.0, 1.0) < p; }
  // How many elements of a density per square metre this surface gets.
  int count(double per_m2) { return int(std::lround(per_m2 * width_m() * height_m() * uniform(0.7, 1.3))); }
};

using Color = Eigen::Vector3f;

cv::Scalar scalar(const Color& c) {
  return cv::Scalar(std::clamp(c.x(), 0.f, 1.f) * 255, std::clamp(c.y(), 0.f, 1.f) * 255,
                    std::clamp(c.z(), 0.f, 1.f) * 255);
}

// A colour near `c`: brightness ×(1 ± spread) and a slight shift of hue.
Color vary(Canvas& cv, const Color& c, double spread) {
  const float b = float(1 + cv.uniform(-spread, spread));
  const Color shift(float(cv.uniform(-spread, spread)), float(cv.uniform(-spread, spread)),
                    float(cv.uniform(-spread, spread)));
  return (c * b + 0.15f * shift).cwiseMax(0.f).cwiseMin(1.f);
}

Color random_color(Canvas& cv) {
  return Color(float(cv.uniform(0.0, 1.0)), float(cv.uniform(0.0, 1.0)), float(cv.uniform(0.0, 1.0)));
}

// Dark on light or light on dark against `base`, so marks always show.
Color contrasting(Canvas& cv, const Color& base) {
  const float lum = base.mean();
  const Color c = random_color(cv);
  return lum > 0.5f ? Color(c * 0.35f) : Color(c * 0.3f + Color::Constant(0.65f));
}

// Value noise with features of about `feature_m` metres, in [−1, 1]: a random grid resized bicubically.
cv::Mat noise(Canvas& cv, int w, int h, double feature_m) {
  const double cells = std::max(1.0, feature_m * cv.ppm);
  const int gw = std::min(w, int(std::ceil(w / cells)) + 2), gh = std::min(h, int(std::ceil(h / cells)) + 2);
  cv::Mat g(std::max(gh, 2), std::max(gw, 2), CV_32F);
  cv.rng.fill(g, cv::RNG::UNIFORM, -1.0, 1.0);
  cv::Mat out;
  cv::resize(g, out, cv::Size(w, h), 0, 0, gw >= w ? cv::INTER_NEAREST : cv::INTER_CUBIC);
  return out;
}

// Fills `roi` of the canvas with `base` modulated by multi-scale noise: brightness ×(1 + contrast·n) where n sums
// octaves from `largest_m` down to the texel, and a low-frequency colour drift.
void fill_noise(Canvas& cv, const cv::Rect& roi, const Color& base, double contrast, double largest_m,
                double anisotropy = 1) {
  const int w = roi.width, h = roi.height;
  if (w <= 0 || h <= 0) return;
  cv::Mat n = cv::Mat::zeros(h, w, CV_32F);
  double amp = 1, total = 0;
  for (double f = largest_m; f * cv.ppm >= 0.7; f /= 2.7) {
    cv::Mat o;
    if (anisotropy == 1) {
      o = noise(cv, w, h, f);
    } else {  // grain: features stretched along the rows
      cv::Mat sq = noise(cv, std::max(2, int(w / anisotropy)), h, f);
      cv::resize(sq, o, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
    }
    n += amp * o;
    total += amp;
    amp *= 0.85;
  }
  if (total > 0) n /= total;
  std::vector<cv::Mat> drift(3);
  for (auto& d : drift) d = noise(cv, w, h, largest_m * 1.5);
  cv::Mat region = cv.img(roi);
  for (int y = 0; y < h; ++y) {
    const float* np = n.ptr<float>(y);
    const float* d0 = drift[0].ptr<float>(y);
    const float* d1 = drift[1].ptr<float>(y);
    const float* d2 = drift[2].ptr<float>(y);
    cv::Vec3b* out = region.ptr<cv::Vec3b>(y);
    for (int x = 0; x < w; ++x) {
      const float b = 1 + float(contrast) * 1.8f * np[x];
      const float d[3] = {d0[x], d1[x], d2[x]};
      for (int c = 0; c < 3; ++c) {
        out[x][c] = cv::saturate_cast<uchar>(255.f * (base[c] * b + 0.05f * d[c]));
      }
    }
  }
}

// Fine grain over everything (weathering, pores, dust): brightness ×(1 ± amount) at a few texels' scale, so no
// patch is smooth enough to leave SIFT without a keypoint.
void grain(Canvas& cv, double amount) {
  cv::Mat n = noise(cv, cv.img.cols, cv.img.rows, 3.0 / cv.ppm) + 0.5 * noise(cv, cv.img.cols, cv.img.rows, 8.0 / cv.ppm);
  cv::Mat gain;
  n.convertTo(gain, CV_32F, amount / 1.5, 1.0);
  cv::Mat f;
  cv.img.convertTo(f, CV_32FC3);
  cv::Mat g3;
  cv::merge(std::vector<cv::Mat>{gain, gain, gain}, g3);
  cv::multiply(f, g3, f);
  f.convertTo(cv.img, CV_8UC3);
}

cv::Rect clip(const Canvas& cv, cv::Rect r) { return r & cv::Rect(0, 0, cv.img.cols, cv.img.rows); }

const char kGlyphs[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789abcdefghkmnpqrstuvwxyz#&%+";

std::string random_text(Canvas& cv, int lo, int hi) {
  std::string s;
  const int n = cv.uniform_int(lo, hi);
  for (int i = 0; i < n; ++i) s += kGlyphs[cv.uniform_int(0, int(sizeof kGlyphs) - 2)];
  return s;
}

// A random word of glyphs `height_m` tall with its top-left at (x_m, y_m).
void text(Canvas& cv, double x_m, double y_m, double height_m, const Color& color, int lo = 2, int hi = 9) {
  static const int kFonts[] = {cv::FONT_HERSHEY_SIMPLEX, cv::FONT_HERSHEY_DUPLEX, cv::FONT_HERSHEY_COMPLEX,
                               cv::FONT_HERSHEY_TRIPLEX, cv::FONT_HERSHEY_PLAIN, cv::FONT_HERSHEY_SCRIPT_SIMPLEX};
  const int font = kFonts[cv.uniform_int(0, 5)] | (cv.chance(0.2) ? cv::FONT_ITALIC : 0);
  const std::string s = random_text(cv, lo, hi);
  int base = 0;
  const cv::Size unit = cv::getTextSize(s, font, 1.0, 1, &base);
  const double scale = std::max(0.15, height_m * cv.ppm / std::max(1, unit.height));
  const int thickness = std::max(1, int(std::lround(scale * cv.uniform(0.8, 2.5))));
  cv::putText(cv.img, s, cv.px(x_m, y_m + height_m), font, scale, scalar(color), thickness, cv::LINE_AA);
}

// Random text all over a region, `per_m2` words per square metre.
void scatter_text(Canvas& cv, double per_m2, double lo_m, double hi_m, const Color& base, double y0 = 0,
                  double y1 = -1) {
  if (y1 < 0) y1 = cv.height_m();
  const int n = int(std::lround(per_m2 * cv.width_m() * (y1 - y0) * cv.uniform(0.7, 1.3)));
  for (int i = 0; i < n; ++i) {
    const double h = cv.uniform(lo_m, hi_m);
    text(cv, cv.uniform(-0.2 * cv.width_m() / 10, cv.width_m()), cv.uniform(y0, y1), h, contrasting(cv, base));
  }
}

// Random polylines: scratches, cracks, graffiti.
void strokes(Canvas& cv, int n, double length_m, double width_m, const Color& base, double y0 = 0, double y1 = -1) {
  if (y1 < 0) y1 = cv.height_m();
  for (int i = 0; i < n; ++i) {
    std::vector<cv::Point> pts;
    double x = cv.uniform(0, cv.width_m()), y = cv.uniform(y0, y1), a = cv.uniform(0, 2 * CV_PI);
    const int segments = cv.uniform_int(2, 7);
    const double step = length_m / segments;
    for (int k = 0; k <= segments; ++k) {
      pts.push_back(cv.px(x, y));
      a += cv.uniform(-1.2, 1.2);
      x += step * std::cos(a);
      y += step * std::sin(a);
    }
    const Color c = cv.chance(0.5) ? contrasting(cv, base) : vary(cv, base, 0.5);
    cv::polylines(cv.img, pts, false, scalar(c), cv.len(width_m * cv.uniform(0.5, 1.5)), cv::LINE_AA);
  }
}

// Random filled ellipses: stains, patches, leaves.
void blobs(Canvas& cv, int n, double lo_m, double hi_m, const Color& base, double spread) {
  for (int i = 0; i < n; ++i) {
    const cv::Size axes(cv.len(cv.uniform(lo_m, hi_m)), cv.len(cv.uniform(lo_m, hi_m)));
    cv::ellipse(cv.img, cv.px(cv.uniform(0, cv.width_m()), cv.uniform(0, cv.height_m())), axes,
                cv.uniform(0, 180), 0, 360, scalar(vary(cv, base, spread)), cv::FILLED, cv::LINE_AA);
  }
}

// A framed picture or poster: its own noise, shapes and words.
void poster(Canvas& cv, double x, double y, double w, double h) {
  const cv::Rect r = clip(cv, cv::Rect(cv.px(x, y), cv.px(x + w, y + h)));
  if (r.width < 3 || r.height < 3) return;
  const Color bg = random_color(cv);
  fill_noise(cv, r, bg, 0.3, std::max(w, h) / 2);
  Canvas inner{cv.img(r), cv.ppm, cv::RNG(cv.rng.next())};
  blobs(inner, cv.uniform_int(1, 6), 0.05 * w, 0.4 * w, random_color(cv), 0.5);
  for (int k = cv.uniform_int(1, 4); k > 0; --k) {
    text(inner, inner.uniform(0, 0.6 * w), inner.uniform(0, 0.8 * h), inner.uniform(0.06, 0.22) * h,
         contrasting(inner, bg));
  }
  cv::rectangle(cv.img, r, scalar(contrasting(cv, bg)), cv.len(0.01 + 0.02 * w), cv::LINE_AA);
}

// Windows on a façade, floor by floor; each pane differs (glass tone, reflections, blinds, sills, signs).
void windows(Canvas& cv, const Color& wall) {
  const double floor_h = cv.uniform(2.9, 3.6), pitch = cv.uniform(2.2, 3.4), win_w = cv.uniform(0.9, 1.5);
  const double win_h = cv.uniform(1.3, 1.9), margin = cv.uniform(0.3, 1.2);
  const Color frame = cv.chance(0.5) ? Color(0.92f, 0.92f, 0.9f) : vary(cv, Color(0.25f, 0.22f, 0.2f), 0.3);
  const double height = cv.height_m();
  // Ground floor (the bottom of the texture): a shop band with a sign, doors and posters.
  const double shop_top = height - floor_h;
  if (height > floor_h * 1.2) {
    const double sign_y = shop_top + 0.2;
    for (double x = margin; x + 2 < cv.width_m(); x += cv.uniform(3, 7)) {
      const double sw = cv.uniform(1.5, 4.0);
      const cv::Rect sign = clip(cv, cv::Rect(cv.px(x, sign_y), cv.px(x + sw, sign_y + 0.6)));
      const Color bg = random_color(cv);
      fill_noise(cv, sign, bg, 0.15, 0.5);
      text(cv, x + 0.1, sign_y + 0.08, 0.42, contrasting(cv, bg), 3, 10);
      if (cv.chance(0.7)) poster(cv, x + cv.uniform(0, sw), height - cv.uniform(1.2, 2.0), cv.uniform(0.4, 0.9),
                                 cv.uniform(0.6, 1.1));
      if (cv.chance(0.5)) {  // a door
        const double dx = x + cv.uniform(0, sw);
        const cv::Rect door = clip(cv, cv::Rect(cv.px(dx, height - 2.2), cv.px(dx + 1.0, height)));
        fill_noise(cv, door, vary(cv, Color(0.35f, 0.25f, 0.18f), 0.4), 0.2, 0.6, 6);
      }
    }
  }
  const Color cornice = vary(cv, wall, 0.3);
  for (double y = shop_top; y > 0; y -= floor_h) {
    const cv::Rect band = clip(cv, cv::Rect(cv.px(0, y - 0.12), cv.px(cv.width_m(), y + 0.05)));
    if (band.area() > 0) fill_noise(cv, band, cornice, 0.3, 0.4);
  }
  for (double top = margin * 0.5; top + win_h < shop_top; top += floor_h) {
    for (double x = margin; x + win_w < cv.width_m(); x += pitch * cv.uniform(0.95, 1.05)) {
      if (cv.chance(0.06)) continue;  // a blind wall here and there
      const cv::Rect pane = clip(cv, cv::Rect(cv.px(x, top), cv.px(x + win_w, top + win_h)));
      if (pane.area() == 0) continue;
      const Color glass = vary(cv, Color(0.18f, 0.24f, 0.3f), 0.6);
      fill_noise(cv, pane, glass, 0.5, win_w);
      Canvas inner{cv.img(pane), cv.ppm, cv::RNG(cv.rng.next())};
      if (inner.chance(0.4)) {  // a blind or curtain, drawn part way
        const cv::Rect blind(0, 0, pane.width, int(pane.height * inner.uniform(0.1, 0.9)));
        fill_noise(inner, blind, random_color(inner), 0.2, 0.4);
        for (int y = 0; y < blind.height; y += std::max(2, inner.len(0.04)))
          cv::line(inner.img, {0, y}, {pane.width, y}, scalar(vary(inner, glass, 0.3)), 1, cv::LINE_AA);
      }
      if (inner.chance(0.3)) blobs(inner, inner.uniform_int(1, 4), 0.05, 0.25, random_color(inner), 0.4);
      if (inner.chance(0.15)) text(inner, 0.05, inner.uniform(0.1, 0.8 * win_h), 0.15, random_color(inner));
      cv::rectangle(cv.img, pane, scalar(frame), cv.len(0.06), cv::LINE_AA);
      cv::line(cv.img, cv.px(x + win_w / 2, top), cv.px(x + win_w / 2, top + win_h), scalar(frame), cv.len(0.04));
      // Sill
      const cv::Rect sill = clip(cv, cv::Rect(cv.px(x - 0.08, top + win_h), cv.px(x + win_w + 0.08, top + win_h + 0.1)));
      cv::rectangle(cv.img, sill, scalar(vary(cv, wall, 0.3)), cv::FILLED);
    }
  }
}

// Staggered courses of bricks, each its own shade.
void bricks(Canvas& cv, const cv::Rect& region, const Color& base) {
  const double bw = cv.uniform(0.2, 0.26), bh = cv.uniform(0.055, 0.075), mortar = 0.012;
  const Color joint = vary(cv, Color(0.75f, 0.73f, 0.68f), 0.15);
  cv::rectangle(cv.img, region, scalar(joint), cv::FILLED);
  int row = 0;
  for (double y = region.y / cv.ppm; y < (region.y + region.height) / cv.ppm; y += bh + mortar, ++row) {
    for (double x = region.x / cv.ppm - (row % 2) * bw / 2; x < (region.x + region.width) / cv.ppm;
         x += bw + mortar) {
      const cv::Rect b = clip(cv, cv::Rect(cv.px(x, y), cv.px(x + bw, y + bh))) & region;
      if (b.area() == 0) continue;
      cv::rectangle(cv.img, b, scalar(vary(cv, base, 0.22)), cv::FILLED);
    }
  }
  // Grime over the whole wall, so no two bricks look alike.
  cv::Mat g(region.height, region.width, CV_8UC3);
  Canvas grime{g, cv.ppm, cv::RNG(cv.rng.next())};
  fill_noise(grime, cv::Rect(0, 0, region.width, region.height), Color::Constant(0.5f), 0.6, 1.5);
  cv::Mat wall = cv.img(region);
  cv::multiply(wall, g, wall, 1.0 / 128);  // grime is ≈ 128 ± contrast: brightness ×(1 ± contrast)
}

// Irregular blocks or tiles (stone walls, paving), each with its own colour and noise.
void blocks(Canvas& cv, double w_lo, double w_hi, double h_lo, double h_hi, const Color& base, double joint_m,
            double contrast) {
  const Color joint = vary(cv, base * 0.6f, 0.2);
  cv.img.setTo(scalar(joint));
  for (double y = 0; y < cv.height_m();) {
    const double h = cv.uniform(h_lo, h_hi);
    for (double x = -cv.uniform(0, w_hi); x < cv.width_m();) {
      const double w = cv.uniform(w_lo, w_hi);
      const cv::Rect r = clip(cv, cv::Rect(cv.px(x + joint_m / 2, y + joint_m / 2), cv.px(x + w - joint_m / 2, y + h - joint_m / 2)));
      if (r.area() > 0) fill_noise(cv, r, vary(cv, base, 0.25), contrast, std::max(w, h));
      x += w;
    }
    y += h;
  }
}

// Planks along the rows with stretched grain and knots.
void planks(Canvas& cv, const Color& base, double plank_m) {
  for (double y = 0; y < cv.height_m(); y += plank_m) {
    for (double x = -cv.uniform(0, 2.0); x < cv.width_m();) {
      const double len = cv.uniform(0.8, 2.4);
      const cv::Rect r = clip(cv, cv::Rect(cv.px(x, y), cv.px(x + len, y + plank_m)));
      if (r.area() > 0) {
        fill_noise(cv, r, vary(cv, base, 0.2), 0.35, plank_m, 8);
        Canvas p{cv.img(r), cv.ppm, cv::RNG(cv.rng.next())};
        blobs(p, p.uniform_int(0, 2), 0.01, 0.03, base * 0.5f, 0.2);
        cv::rectangle(cv.img, r, scalar(base * 0.45f), 1);
      }
      x += len;
    }
  }
}

// Rectangular panels with rivets and labels (metal).
void panels(Canvas& cv, const Color& base) {
  const double pw = cv.uniform(0.4, 0.9), ph = cv.uniform(0.4, 0.9);
  for (double y = 0; y < cv.height_m(); y += ph) {
    for (double x = 0; x < cv.width_m(); x += pw) {
      const cv::Rect r = clip(cv, cv::Rect(cv.px(x, y), cv.px(x + pw, y + ph)));
      if (r.area() == 0) continue;
      fill_noise(cv, r, vary(cv, base, 0.25), 0.4, 0.3);
      cv::rectangle(cv.img, r, scalar(base * 0.5f), cv.len(0.01), cv::LINE_AA);
      for (double rx = x + 0.05; rx < x + pw; rx += cv.uniform(0.1, 0.3)) {
        cv::circle(cv.img, cv.px(rx, y + 0.05), cv.len(0.008), scalar(base * 0.4f), cv::FILLED, cv::LINE_AA);
      }
      if (cv.chance(0.6)) poster(cv, x + 0.05, y + 0.1, cv.uniform(0.15, 0.35), cv.uniform(0.1, 0.3));
    }
  }
}

// A row of book spines standing on the texture's bottom edge: each its own width, height, colour and title.
void book_spines(Canvas& cv, const Color& base) {
  cv.img.setTo(scalar(base));  // the shelf's shadowed back between and above the books
  for (double x = 0; x < cv.width_m();) {
    const double w = cv.uniform(0.018, 0.06);
    const double top = cv.uniform(0.0, 0.3) * cv.height_m();
    const cv::Rect r = clip(cv, cv::Rect(cv.px(x, top), cv.px(x + w, cv.height_m())));
    x += w;
    if (r.width < 2 || r.height < 2) continue;
    const Color c = Color(random_color(cv) * 0.8f + Color::Constant(0.1f));
    fill_noise(cv, r, c, 0.2, 0.1);
    // The title runs along the spine: drawn level on the spine turned a quarter, then turned back.
    cv::Mat turned;
    cv::rotate(cv.img(r), turned, cv::ROTATE_90_COUNTERCLOCKWISE);
    Canvas t{turned, cv.ppm, cv::RNG(cv.rng.next())};
    const Color ink = contrasting(t, c);
    text(t, t.uniform(0.01, 0.06), 0.2 * w, 0.55 * w, ink, 3, 12);
    for (int k = t.uniform_int(0, 3); k > 0; --k) {  // bands across the spine
      const int at = t.uniform_int(0, turned.cols - 1);
      cv::line(turned, {at, 0}, {at, turned.rows}, scalar(ink), t.len(0.002));
    }
    cv::Mat back = cv.img(r);
    cv::rotate(turned, back, cv::ROTATE_90_CLOCKWISE);  // same size: written into the spine's texels
  }
}

void draw(Canvas& cv, Material m, const Color& base) {
  const cv::Rect all(0, 0, cv.img.cols, cv.img.rows);
  switch (m) {
    case Material::flat:
      cv.img.setTo(scalar(base));
      return;
    case Material::facade:
      fill_noise(cv, all, base, 0.3, 2.0);
      blobs(cv, cv.count(0.4), 0.05, 0.5, base, 0.2);  // stains and patches of plaster
      for (int i = cv.count(0.04); i > 0; --i)
        poster(cv, cv.uniform(0, cv.width_m()), cv.uniform(0, cv.height_m()), cv.uniform(0.4, 1.2), cv.uniform(0.5, 1.4));
      windows(cv, base);
      strokes(cv, cv.count(0.05), 1.0, 0.03, base, std::max(0.0, cv.height_m() - 2.5));
      scatter_text(cv, 0.08, 0.15, 0.5, base, std::max(0.0, cv.height_m() - 3.0));
      return;
    case Material::brick:
      bricks(cv, all, base);
      windows(cv, base);
      strokes(cv, cv.count(0.06), 1.2, 0.035, base, std::max(0.0, cv.height_m() - 2.5));
      scatter_text(cv, 0.05, 0.2, 0.6, base, std::max(0.0, cv.height_m() - 3.0));
      return;
    case Material::stone:
      blocks(cv, 0.3, 0.8, 0.2, 0.45, base, 0.015, 0.25);
      strokes(cv, cv.count(0.4), 0.4, 0.008, base);
      scatter_text(cv, 0.6, 0.05, 0.25, base);
      for (int i = cv.count(0.1); i > 0; --i)
        poster(cv, cv.uniform(0, cv.width_m()), cv.uniform(0, cv.height_m()), cv.uniform(0.3, 0.7), cv.uniform(0.4, 0.9));
      return;
    case Material::paving:
      blocks(cv, 0.3, 0.7, 0.3, 0.6, base, 0.015, 0.2);
      strokes(cv, cv.count(0.15), 0.8, 0.01, base * 0.4f);  // cracks
      blobs(cv, cv.count(0.15), 0.05, 0.4, base, 0.35);     // stains
      strokes(cv, cv.count(0.01), 3.0, 0.08, Color(0.95f, 0.92f, 0.6f));  // painted marks
      scatter_text(cv, 0.03, 0.3, 0.9, base);
      blobs(cv, cv.count(1.5), 0.01, 0.04, base * 0.5f, 0.6);  // pebbles and litter
      return;
    case Material::wood:
      planks(cv, base, cv.uniform(0.1, 0.2));
      blobs(cv, cv.count(6.0), 0.005, 0.03, base * 0.6f, 0.3);  // knots, nail holes, stains
      scatter_text(cv, 1.0, 0.03, 0.2, base);                   // stencils, labels, carvings
      strokes(cv, cv.count(2.0), 0.3, 0.004, base);
      return;
    case Material::metal:
      panels(cv, base);
      strokes(cv, cv.count(2.0), 0.3, 0.005, base);
      blobs(cv, cv.count(3.0), 0.01, 0.06, base, 0.5);  // dents, rust and stickers
      scatter_text(cv, 2.0, 0.03, 0.12, base);
      return;
    case Material::plaster:  // an indoor wall, lived in: pictures, notes, pin boards, scribbles, marks
      fill_noise(cv, all, base, 0.22, 0.6);
      blobs(cv, cv.count(4.0), 0.01, 0.12, base, 0.3);
      for (int i = cv.count(1.2); i > 0; --i)
        poster(cv, cv.uniform(-0.2, cv.width_m()), cv.uniform(0, cv.height_m()), cv.uniform(0.15, 0.7),
               cv.uniform(0.15, 0.7));
      for (int i = cv.count(3.0); i > 0; --i)  // notes and labels
        poster(cv, cv.uniform(0, cv.width_m()), cv.uniform(0, cv.height_m()), cv.uniform(0.05, 0.15),
               cv.uniform(0.05, 0.15));
      strokes(cv, cv.count(3.0), 0.25, 0.003, base);
      scatter_text(cv, 6.0, 0.015, 0.08, base);
      return;
    case Material::floor:
      planks(cv, base, cv.uniform(0.12, 0.2));
      blobs(cv, cv.count(0.3), 0.02, 0.15, base, 0.4);
      scatter_text(cv, 0.2, 0.03, 0.1, base);
      return;
    case Material::ceiling:
      fill_noise(cv, all, base, 0.1, 1.0);
      blocks(cv, 0.6, 0.6, 0.6, 0.6, base, 0.02, 0.12);
      blobs(cv, cv.count(0.8), 0.02, 0.12, base, 0.3);
      strokes(cv, cv.count(0.4), 0.4, 0.004, base);
      scatter_text(cv, 0.3, 0.03, 0.1, base);
      return;
    case Material::books:
      book_spines(cv, base);
      return;
    case Material::fabric:
      fill_noise(cv, all, base, 0.3, 0.3);
      blobs(cv, cv.count(40), 0.01, 0.05, base, 0.5);
      strokes(cv, cv.count(3), 0.15, 0.005, base);
      scatter_text(cv, 2.0, 0.02, 0.06, base);
      return;
  }
}

}  // namespace

cv::Mat draw_texture(const Surface& surface, double texel_size, uint64_t seed, double* texels_per_metre) {
  const double wm = surface.u.norm(), hm = surface.v.norm();
  // Square texels: the finer of the asked density and what the size cap allows.
  const double ppm = std::min(1.0 / texel_size, kMaxTextureSide / std::max(wm, hm));
  const int w = std::clamp(int(std::lround(wm * ppm)), 2, kMaxTextureSide);
  const int h = std::clamp(int(std::lround(hm * ppm)), 2, kMaxTextureSide);
  Canvas cv{cv::Mat(h, w, CV_8UC3, cv::Scalar::all(0)), ppm, cv::RNG(seed ? seed : 0x9E3779B97F4A7C15ull)};
  draw(cv, surface.material, surface.color);
  if (surface.material != Material::flat) grain(cv, 0.08);
  if (texels_per_metre) *texels_per_metre = ppm;
  return cv.img;
}

Texture make_texture(const Surface& surface, double texel_size, uint64_t seed) {
  Texture t;
  t.levels.push_back(draw_texture(surface, texel_size, seed, &t.texels_per_metre));
  while (std::min(t.levels.back().cols, t.levels.back().rows) >= 4) {
    cv::Mat next;
    cv::pyrDown(t.levels.back(), next);
    t.levels.push_back(next);
  }
  return t;
}

}  // namespace sppnet::synth::render
