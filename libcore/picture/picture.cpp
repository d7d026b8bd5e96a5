// SVG of an assembly frame (see picture.hpp).
#include "picture/picture.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace gran::picture {
namespace {

// Fixed, locale-free formatting so identical input gives identical bytes.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", std::abs(v) < 5e-5 ? 0.0 : v);
  std::string s(buf);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

// Disk fills, shared by the disks and their key.
constexpr const char* kSmallFill = "#9ecae1";
constexpr const char* kLargeFill = "#fdae6b";
constexpr const char* kRattlerFill = "#f0f0f0";

struct Box {
  double x0, y0, x1, y1;
  bool meets(const Box& b) const { return x0 < b.x1 && b.x0 < x1 && y0 < b.y1 && b.y0 < y1; }
};

}  // namespace

std::string valence_colour(int m) {
  static const char* pal[] = {"#ffffcc", "#d9f0a3", "#addd8e", "#78c679", "#41ab5d", "#238443"};
  const int k = std::clamp(m - 3, 0, 5);
  return pal[k];
}

std::string assembly_svg(const Assembly& a, const std::vector<Contact>& contacts,
                         const topology::Topology* topo, const Style& st) {
  const Mat2& H = a.cell.H;
  const Vec2 c0 = Vec2::Zero(), c1 = H.col(0), c2 = H.col(0) + H.col(1), c3 = H.col(1);
  const Box cell{std::min({c0.x(), c1.x(), c2.x(), c3.x()}), std::min({c0.y(), c1.y(), c2.y(), c3.y()}),
                 std::max({c0.x(), c1.x(), c2.x(), c3.x()}), std::max({c0.y(), c1.y(), c2.y(), c3.y()})};
  const double W = cell.x1 - cell.x0, Hh = cell.y1 - cell.y0;
  double dmean = 0;
  for (double r : a.radius) dmean += 2 * r;
  dmean = a.size() ? dmean / a.size() : 1.0;
  const double pad = 0.02 * std::max(W, Hh);
  const bool legend = st.voids && topo;           // void valence key
  const bool key = st.disks || st.force_chains;   // species, rattlers, force-chain width key
  const double caption =
      (st.title.empty() ? 0.0 : 0.06 * Hh) + (legend ? 0.05 * Hh : 0.0) + (key ? 0.05 * Hh : 0.0);
  const double px = st.width_px / (W + 2 * pad);

  std::vector<Vec2> offsets;
  for (int j = -1; j <= 1; ++j)
    for (int i = -1; i <= 1; ++i) offsets.push_back(a.cell.image_offset({i, j}));

  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(st.width_px) << "\" height=\""
    << num(px * (Hh + 2 * pad + caption)) << "\" viewBox=\"" << num(cell.x0 - pad) << " "
    << num(-(cell.y1 + pad)) << " " << num(W + 2 * pad) << " " << num(Hh + 2 * pad + caption) << "\">\n"
    << "<!-- granular toolkit: assembly picture; x1 right, x2 up; cell units -->\n"
    << "<rect x=\"" << num(cell.x0 - pad) << "\" y=\"" << num(-(cell.y1 + pad)) << "\" width=\""
    << num(W + 2 * pad) << "\" height=\"" << num(Hh + 2 * pad + caption) << "\" fill=\"white\"/>\n"
    << "<defs><clipPath id=\"cell\"><polygon points=\"" << num(c0.x()) << "," << num(c0.y()) << " "
    << num(c1.x()) << "," << num(c1.y()) << " " << num(c2.x()) << "," << num(c2.y()) << " "
    << num(c3.x()) << "," << num(c3.y()) << "\"/></clipPath></defs>\n"
    // y up: flip about the x axis; the viewBox above is in flipped coordinates.
    << "<g transform=\"scale(1,-1)\">\n<g clip-path=\"url(#cell)\">\n";

  // ---- voids: polygons of centres, unwrapped along the walk, shaded by valence
  if (st.voids && topo) {
    o << "<g id=\"voids\" stroke=\"none\">\n";
    for (int f = 0; f < topo->n_faces(); ++f) {
      if (topo->flag[f] != topology::kVoid) continue;
      std::vector<Vec2> X;
      Vec2 x = a.position[topo->origin(topo->boundary[topo->face_start[f]])];
      for (int r = topo->face_start[f]; r < topo->face_start[f + 1]; ++r) {
        const int h = topo->boundary[r];
        X.push_back(x);
        x += a.position[topo->target(h)] + a.cell.image_offset(topo->shift(h)) - a.position[topo->origin(h)];
      }
      Box b{X[0].x(), X[0].y(), X[0].x(), X[0].y()};
      for (const Vec2& v : X)
        b = {std::min(b.x0, v.x()), std::min(b.y0, v.y()), std::max(b.x1, v.x()), std::max(b.y1, v.y())};
      for (const Vec2& off : offsets) {
        if (!Box{b.x0 + off.x(), b.y0 + off.y(), b.x1 + off.x(), b.y1 + off.y()}.meets(cell)) continue;
        o << "<polygon fill=\"" << valence_colour(topo->valence[f]) << "\" points=\"";
        for (std::size_t k = 0; k < X.size(); ++k)
          o << (k ? " " : "") << num(X[k].x() + off.x()) << "," << num(X[k].y() + off.y());
        o << "\"/>\n";
      }
    }
    o << "</g>\n";
  }

  // ---- disks by species; rattlers pale and dashed
  if (st.disks) {
    o << "<g id=\"disks\" stroke=\"#333333\" stroke-width=\"" << num(0.02 * dmean) << "\">\n";
    for (std::size_t p = 0; p < a.size(); ++p) {
      const bool rattler = topo && topo->rattler.size() == a.size() && topo->rattler[p];
      const char* fill = rattler ? kRattlerFill : (a.species[p] == kLarge ? kLargeFill : kSmallFill);
      const double r = a.radius[p];
      for (const Vec2& off : offsets) {
        const Vec2 x = a.position[p] + off;
        if (!Box{x.x() - r, x.y() - r, x.x() + r, x.y() + r}.meets(cell)) continue;
        o << "<circle cx=\"" << num(x.x()) << "\" cy=\"" << num(x.y()) << "\" r=\"" << num(r)
          << "\" fill=\"" << fill << "\" fill-opacity=\"0.75\"" << (rattler ? " stroke-dasharray=\"0.1 0.1\"" : "")
          << "/>\n";
      }
    }
    o << "</g>\n";
  }

  // ---- contact network and force chains
  double fmean = 0;
  for (const Contact& c : contacts) fmean += c.fn;
  fmean = contacts.empty() ? 0.0 : fmean / contacts.size();
  auto segment = [&](const Contact& c, const std::string& attrs) {
    const Vec2 xi = a.position[c.i];
    const Vec2 xj = xi + (a.position[c.j] + a.cell.image_offset(c.shift) - xi);
    const double m = 0.5 * dmean;  // margin: line width, and axis-parallel lines have empty boxes
    const Box b{std::min(xi.x(), xj.x()) - m, std::min(xi.y(), xj.y()) - m, std::max(xi.x(), xj.x()) + m,
                std::max(xi.y(), xj.y()) + m};
    for (const Vec2& off : offsets) {
      if (!Box{b.x0 + off.x(), b.y0 + off.y(), b.x1 + off.x(), b.y1 + off.y()}.meets(cell)) continue;
      o << "<line x1=\"" << num(xi.x() + off.x()) << "\" y1=\"" << num(xi.y() + off.y()) << "\" x2=\""
        << num(xj.x() + off.x()) << "\" y2=\"" << num(xj.y() + off.y()) << "\"" << attrs << "/>\n";
    }
  };
  if (st.contacts) {
    o << "<g id=\"contacts\" stroke=\"#555555\" stroke-width=\"" << num(0.03 * dmean) << "\">\n";
    for (const Contact& c : contacts) segment(c, "");
    o << "</g>\n";
  }
  if (st.force_chains && fmean > 0) {
    o << "<g id=\"force_chains\" stroke=\"#a50f15\" stroke-linecap=\"round\">\n";
    for (const Contact& c : contacts) {
      if (c.fn < st.chain_threshold * fmean) continue;
      segment(c, " stroke-width=\"" + num(st.chain_width * dmean * c.fn / fmean) + "\"");
    }
    o << "</g>\n";
  }
  o << "</g>\n";  // clip
  o << "<polygon fill=\"none\" stroke=\"black\" stroke-width=\"" << num(0.04 * dmean) << "\" points=\""
    << num(c0.x()) << "," << num(c0.y()) << " " << num(c1.x()) << "," << num(c1.y()) << " " << num(c2.x())
    << "," << num(c2.y()) << " " << num(c3.x()) << "," << num(c3.y()) << "\"/>\n";
  o << "</g>\n";  // flip
  double y = -cell.y0 + pad;  // top of the caption strip (screen coordinates, y down)
  if (!st.title.empty()) {
    const double h = 0.06 * Hh;
    o << "<text x=\"" << num(cell.x0) << "\" y=\"" << num(y + 0.7 * h)
      << "\" font-family=\"sans-serif\" font-size=\""
      << num(std::min(0.6 * h, W / (0.55 * static_cast<double>(st.title.size())))) << "\">" << escape(st.title)
      << "</text>\n";
    y += h;
  }
  if (legend) {  // void valence key: m = 3 .. 8+
    const double h = 0.05 * Hh, box = 0.6 * h, fs = 0.55 * h;
    double x = cell.x0;
    o << "<g id=\"legend\" font-family=\"sans-serif\" font-size=\"" << num(fs) << "\">\n"
      << "<text x=\"" << num(x) << "\" y=\"" << num(y + 0.75 * h) << "\">void valence</text>\n";
    x += 7.5 * fs;
    for (int m = 3; m <= 8; ++m) {
      o << "<rect x=\"" << num(x) << "\" y=\"" << num(y + 0.2 * h) << "\" width=\"" << num(box) << "\" height=\""
        << num(box) << "\" fill=\"" << valence_colour(m) << "\" stroke=\"#333333\" stroke-width=\"" << num(0.02 * dmean)
        << "\"/>\n<text x=\"" << num(x + box + 0.3 * fs) << "\" y=\"" << num(y + 0.75 * h) << "\">" << m
        << (m == 8 ? "+" : "") << "</text>\n";
      x += box + 2.5 * fs;
    }
    o << "</g>\n";
    y += h;
  }
  if (key) {  // species and rattlers as drawn; chain widths at 1, 2, 4 mean normal forces
    // entries and their widths in font sizes (a glyph ~ 0.55 font size), so the row can be fitted to W
    const bool rattlers = st.disks && topo && topo->rattler.size() == a.size();
    const bool chains = st.force_chains && fmean > 0;
    const char* chain_label = "chain f_n/&lt;f_n&gt;";  // 15 glyphs
    std::vector<int> widths;
    for (int k : {1, 2, 4})
      if (k >= st.chain_threshold) widths.push_back(k);  // only widths that can appear
    auto disk_units = [](std::size_t glyphs) { return 2.3 + 0.55 * static_cast<double>(glyphs); };
    double units = 0;
    if (st.disks) units += disk_units(5) + disk_units(5) + (rattlers ? disk_units(7) : 0.0);
    if (chains) units += 0.55 * 15 + 0.5 + 3.15 * static_cast<double>(widths.size());
    const double h = 0.05 * Hh, fs = std::min(0.55 * h, units > 0 ? W / units : h), r = 0.5 * fs, sw = 0.02 * dmean;
    const double cy = y + 0.5 * h, ty = cy + 0.35 * fs;
    double x = cell.x0;
    o << "<g id=\"key\" font-family=\"sans-serif\" font-size=\"" << num(fs) << "\">\n";
    auto disk = [&](const char* fill, const char* label, bool dashed) {
      o << "<circle cx=\"" << num(x + r) << "\" cy=\"" << num(cy) << "\" r=\"" << num(r) << "\" fill=\"" << fill
        << "\" fill-opacity=\"0.75\" stroke=\"#333333\" stroke-width=\"" << num(sw) << "\""
        << (dashed ? " stroke-dasharray=\"0.1 0.1\"" : "") << "/>\n<text x=\"" << num(x + 2 * r + 0.3 * fs)
        << "\" y=\"" << num(ty) << "\">" << label << "</text>\n";
      x += fs * disk_units(std::char_traits<char>::length(label));
    };
    if (st.disks) {
      disk(kSmallFill, "small", false);
      disk(kLargeFill, "large", false);
      if (rattlers) disk(kRattlerFill, "rattler", true);
    }
    if (chains) {
      o << "<text x=\"" << num(x) << "\" y=\"" << num(ty) << "\">" << chain_label << "</text>\n";
      x += (0.55 * 15 + 0.5) * fs;
      for (int k : widths) {
        // round caps reach half a width past the ends: inset them so the sample spans [x, x + len]
        const double len = 1.2 * fs, w = st.chain_width * dmean * k, inset = std::min(0.5 * w, 0.5 * len);
        o << "<line x1=\"" << num(x + inset) << "\" y1=\"" << num(cy) << "\" x2=\"" << num(x + len - inset)
          << "\" y2=\"" << num(cy) << "\" stroke=\"#a50f15\" stroke-linecap=\"round\" stroke-width=\"" << num(w)
          << "\"/>\n<text x=\"" << num(x + len + 0.4 * fs) << "\" y=\"" << num(ty) << "\">" << k << "</text>\n";
        x += 3.15 * fs;
      }
    }
    o << "</g>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace gran::picture
