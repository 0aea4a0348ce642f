// The report's SVG plotting helper (see svg_plot.h).
#include "axxb/report/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "axxb/lie/core.h"

namespace axxb::report {
namespace {

// Plot-area margins (px): room for the tick labels on the left, the title and legend rows on top
// and the x label at the bottom.
constexpr double kLeft = 74, kRight = 18, kTop = 52, kBottom = 44;

// One decimal is plenty at screen resolution and keeps the paths short.
std::string px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  bool empty() const { return !(lo <= hi); }
};

// The axis range: given limits win; otherwise the data range padded by 3% (a flat range
// widens to +-0.5, or +-5% of its value, so that it still has ticks).
void resolve(double given_lo, double given_hi, Range data, double* lo, double* hi) {
  if (data.empty()) data = Range{0, 1};
  if (data.lo == data.hi) {
    const double d = data.lo == 0 ? 0.5 : 0.05 * std::abs(data.lo);
    data.lo -= d;
    data.hi += d;
  }
  const double pad = 0.03 * (data.hi - data.lo);
  *lo = std::isfinite(given_lo) ? given_lo : data.lo - pad;
  *hi = std::isfinite(given_hi) ? given_hi : data.hi + pad;
  if (!(*lo < *hi)) *hi = *lo + 1;
}

void legend_item(std::ostringstream& o, double* x, const std::string& label,
                 const std::string& swatch) {
  o << "<g class=\"legend-item\">" << swatch << "<text x=\"" << px(*x + 22) << "\" y=\"40\">"
    << xml_escape(label) << "</text></g>\n";
  // About 6.6 px per character at the 12 px font, plus the swatch and a gap.
  *x += 22 + 6.6 * static_cast<double>(label.size()) + 18;
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (target < 2) throw InvalidArgument("nice_ticks: target must be >= 2");
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi) return {};
  if (lo == hi) return {lo};
  const double raw = (hi - lo) / (target - 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  // The smallest 1-2-5 step >= raw: about `target` ticks.
  int f = 1;
  for (int c : {1, 2, 5, 10}) {
    f = c;
    if (c * mag >= raw) break;
  }
  double unit = mag;
  if (f == 10) {
    f = 1;
    unit *= 10;
  }
  // A narrow range can hold a single multiple of that step: go down the 1-2-5 sequence
  // (5 -> 2 -> 1 -> 0.5 ...) until two ticks fit.
  std::vector<double> ticks;
  for (int attempt = 0; attempt < 6; ++attempt) {
    const double step = f * unit;
    ticks.clear();
    const double first = std::ceil(lo / step - 1e-9);
    for (double k = first; k * step <= hi + 1e-9 * step; k += 1) {
      ticks.push_back(std::abs(k) < 0.5 ? 0.0 : k * step);
      if (ticks.size() > 1000) break;
    }
    if (ticks.size() >= 2) break;
    if (f == 1) {
      f = 5;
      unit /= 10;
    } else {
      f = f == 5 ? 2 : 1;
    }
  }
  return ticks;
}

std::string tick_label(double value, double step) {
  char buf[48];
  if (std::abs(value) < std::abs(step) * 1e-9) return "0";
  if (std::abs(value) >= 1e15) {
    std::snprintf(buf, sizeof buf, "%.6g", value);
    return buf;
  }
  // Decimals to resolve the step: 0.05 -> 2, 0.25 -> 2, 2 -> 0, 2e-5 -> 5.
  int decimals = 0;
  double s = std::abs(step);
  while (decimals < 10 && std::abs(s - std::round(s)) > 1e-6 * std::max(1.0, s)) {
    s *= 10;
    ++decimals;
  }
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

void decimate(std::vector<double>* x, std::vector<double>* y, std::size_t max_points) {
  if (x->size() != y->size()) throw InvalidArgument("decimate: x and y differ in length");
  if (max_points < 4) throw InvalidArgument("decimate: max_points must be >= 4");
  const std::size_t n = x->size();
  if (n <= max_points) return;
  // Bin size from the whole series: every run uses the same bins, so a dense run stays dense.
  const std::size_t bin = (2 * n + max_points - 1) / max_points;
  std::vector<double> ox, oy;
  ox.reserve(max_points + 8);
  oy.reserve(max_points + 8);
  std::size_t i = 0;
  while (i < n) {
    if (!std::isfinite((*x)[i]) || !std::isfinite((*y)[i])) {
      // Keep one break marker per run of non-finite entries.
      if (ox.empty() || std::isfinite(oy.back())) {
        ox.push_back((*x)[i]);
        oy.push_back(std::numeric_limits<double>::quiet_NaN());
      }
      ++i;
      continue;
    }
    std::size_t end = i;
    while (end < n && end - i < bin && std::isfinite((*x)[end]) && std::isfinite((*y)[end])) {
      ++end;
    }
    std::size_t kmin = i, kmax = i;
    for (std::size_t k = i; k < end; ++k) {
      if ((*y)[k] < (*y)[kmin]) kmin = k;
      if ((*y)[k] > (*y)[kmax]) kmax = k;
    }
    const std::size_t a = std::min(kmin, kmax), b = std::max(kmin, kmax);
    ox.push_back((*x)[a]);
    oy.push_back((*y)[a]);
    if (b != a) {
      ox.push_back((*x)[b]);
      oy.push_back((*y)[b]);
    }
    i = end;
  }
  *x = std::move(ox);
  *y = std::move(oy);
}

std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

namespace {

// Data coordinates to pixels: the resolved axis ranges mapped onto the plot area.
struct Canvas {
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;  // axis ranges (data units)
  double W = 0, H = 0;                    // whole SVG (px)
  double pw = 0, ph = 0;                  // plot area (px)
  double X(double x) const { return kLeft + (x - x0) / (x1 - x0) * pw; }
  double Y(double y) const { return kTop + (y1 - y) / (y1 - y0) * ph; }
  // Points far outside the view are clamped so that the path stays valid (the clip hides them).
  double cx(double x) const { return std::clamp(X(x), -10 * W, 11 * W); }
  double cy(double y) const { return std::clamp(Y(y), -10 * H, 11 * H); }
};

// The axis ranges from the finite data, the markers and the bands (resolve() pads them and lets
// given limits win). *any_data: some series has a finite point.
Canvas make_canvas(const Plot& p, bool* any_data) {
  Range xr, yr;
  *any_data = false;
  for (const Series& s : p.series) {
    if (s.x.size() != s.y.size()) {
      throw InvalidArgument("svg_plot: series '" + s.label + "' has x and y of different length");
    }
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        xr.add(s.x[i]);
        yr.add(s.y[i]);
        *any_data = true;
      }
    }
  }
  for (const Marker& m : p.markers) (m.vertical ? xr : yr).add(m.value);
  for (const Band& b : p.bands) {
    (b.vertical ? xr : yr).add(b.lo);
    (b.vertical ? xr : yr).add(b.hi);
  }
  Canvas c;
  resolve(p.x_min, p.x_max, xr, &c.x0, &c.x1);
  resolve(p.y_min, p.y_max, yr, &c.y0, &c.y1);
  c.W = p.width;
  c.H = p.height;
  c.pw = c.W - kLeft - kRight;
  c.ph = c.H - kTop - kBottom;
  return c;
}

// The <svg> element's opening, the plot area's clip path, the background and the title.
void write_header(std::ostringstream& o, const Plot& p, const Canvas& c, const std::string& clip) {
  o << "<svg id=\"" << xml_escape(p.id) << "\" class=\"plot\" viewBox=\"0 0 " << p.width << ' '
    << p.height << "\" width=\"" << p.width << "\" height=\"" << p.height
    << "\" font-family=\"sans-serif\" font-size=\"12\" role=\"img\" aria-label=\""
    << xml_escape(p.title) << "\">\n";
  o << "<defs><clipPath id=\"" << xml_escape(clip) << "\"><rect x=\"" << px(kLeft) << "\" y=\""
    << px(kTop) << "\" width=\"" << px(c.pw) << "\" height=\"" << px(c.ph)
    << "\"/></clipPath></defs>\n";
  o << "<rect x=\"0\" y=\"0\" width=\"" << p.width << "\" height=\"" << p.height
    << "\" fill=\"#ffffff\"/>\n";
  o << "<text class=\"title\" x=\"" << px(kLeft) << "\" y=\"18\" font-size=\"14\" "
    << "font-weight=\"bold\">" << xml_escape(p.title) << "</text>\n";
}

// Legend row under the title: one swatch and label per labelled series, then per labelled band.
void write_legend(std::ostringstream& o, const Plot& p) {
  double lx = kLeft;
  for (const Series& s : p.series) {
    if (s.label.empty()) continue;
    std::ostringstream sw;
    if (s.style == SeriesStyle::kLine) {
      sw << "<line x1=\"" << px(lx) << "\" y1=\"36\" x2=\"" << px(lx + 18)
         << "\" y2=\"36\" stroke=\"" << s.color << "\" stroke-width=\""
         << px(std::max(2.0, s.width)) << "\"/>";
    } else {
      sw << "<circle cx=\"" << px(lx + 9) << "\" cy=\"36\" r=\"" << px(std::max(2.5, s.width / 2))
         << "\" fill=\"" << s.color << "\"/>";
    }
    legend_item(o, &lx, s.label, sw.str());
  }
  for (const Band& b : p.bands) {
    if (b.label.empty()) continue;
    std::ostringstream sw;
    sw << "<rect x=\"" << px(lx) << "\" y=\"30\" width=\"18\" height=\"12\" fill=\"" << b.color
       << "\" fill-opacity=\"0.3\"/>";
    legend_item(o, &lx, b.label, sw.str());
  }
}

// Tick spacing (px): room for an x tick label beside the next, and for a y label's line height
// and a gap.
constexpr double kPxPerXTick = 90, kPxPerYTick = 45;

// Grid, ticks and tick labels, and the two axis labels.
void write_axes(std::ostringstream& o, const Plot& p, const Canvas& c) {
  const double pw = c.pw, ph = c.ph;
  const std::vector<double> xt =
      nice_ticks(c.x0, c.x1, std::max(2, static_cast<int>(pw / kPxPerXTick)));
  const std::vector<double> yt =
      nice_ticks(c.y0, c.y1, std::max(2, static_cast<int>(ph / kPxPerYTick)));
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1;
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  o << "<g class=\"grid\" stroke=\"#e4e4e4\" stroke-width=\"1\">";
  for (double t : xt) {
    o << "<line x1=\"" << px(c.X(t)) << "\" y1=\"" << px(kTop) << "\" x2=\"" << px(c.X(t))
      << "\" y2=\"" << px(kTop + ph) << "\"/>";
  }
  for (double t : yt) {
    o << "<line x1=\"" << px(kLeft) << "\" y1=\"" << px(c.Y(t)) << "\" x2=\"" << px(kLeft + pw)
      << "\" y2=\"" << px(c.Y(t)) << "\"/>";
  }
  o << "</g>\n<g class=\"ticks\" fill=\"#333333\">";
  for (double t : xt) {
    o << "<line x1=\"" << px(c.X(t)) << "\" y1=\"" << px(kTop + ph) << "\" x2=\"" << px(c.X(t))
      << "\" y2=\"" << px(kTop + ph + 5) << "\" stroke=\"#333333\"/><text x=\"" << px(c.X(t))
      << "\" y=\"" << px(kTop + ph + 18) << "\" text-anchor=\"middle\">" << tick_label(t, xstep)
      << "</text>";
  }
  for (double t : yt) {
    o << "<line x1=\"" << px(kLeft - 5) << "\" y1=\"" << px(c.Y(t)) << "\" x2=\"" << px(kLeft)
      << "\" y2=\"" << px(c.Y(t)) << "\" stroke=\"#333333\"/><text x=\"" << px(kLeft - 8)
      << "\" y=\"" << px(c.Y(t) + 4) << "\" text-anchor=\"end\">" << tick_label(t, ystep)
      << "</text>";
  }
  o << "</g>\n";
  o << "<text class=\"x-label\" x=\"" << px(kLeft + pw / 2) << "\" y=\"" << px(c.H - 6)
    << "\" text-anchor=\"middle\">" << xml_escape(p.x_label) << "</text>\n";
  o << "<text class=\"y-label\" x=\"14\" y=\"" << px(kTop + ph / 2)
    << "\" text-anchor=\"middle\" transform=\"rotate(-90 14 " << px(kTop + ph / 2) << ")\">"
    << xml_escape(p.y_label) << "</text>\n";
}

void write_bands(std::ostringstream& o, const Plot& p, const Canvas& c) {
  for (const Band& b : p.bands) {
    const double a0 = b.vertical ? c.cx(b.lo) : kLeft, a1 = b.vertical ? c.cx(b.hi) : kLeft + c.pw;
    const double c0 = b.vertical ? kTop : c.cy(b.hi), c1 = b.vertical ? kTop + c.ph : c.cy(b.lo);
    o << "<rect class=\"band\" x=\"" << px(std::min(a0, a1)) << "\" y=\"" << px(std::min(c0, c1))
      << "\" width=\"" << px(std::abs(a1 - a0)) << "\" height=\"" << px(std::abs(c1 - c0))
      << "\" fill=\"" << b.color << "\" fill-opacity=\"0.3\"/>\n";
  }
}

// The path data of one series: a run of finite points per subpath (a non-finite entry lifts
// the pen), or one zero-length segment per point for dots. *points counts the finite points.
std::string series_path(const Series& s, const Canvas& c, std::size_t* points) {
  std::ostringstream d;
  bool pen_down = false;
  *points = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
      pen_down = false;
      continue;
    }
    if (s.style == SeriesStyle::kDots) {
      d << 'M' << px(c.cx(s.x[i])) << ' ' << px(c.cy(s.y[i])) << "h0";
    } else {
      d << (pen_down ? ' ' : 'M') << px(c.cx(s.x[i])) << ' ' << px(c.cy(s.y[i]));
      if (!pen_down) d << 'L';
      pen_down = true;
    }
    ++*points;
  }
  const std::string path = d.str();
  // A trailing "L" (a run of one point) is not valid path data: draw that point as a dot.
  std::string fixed;
  fixed.reserve(path.size());
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (path[i] == 'L' && (i + 1 == path.size() || path[i + 1] == 'M')) {
      fixed += "h0";
    } else {
      fixed += path[i];
    }
  }
  return fixed;
}

void write_series(std::ostringstream& o, const Plot& p, const Canvas& c) {
  for (const Series& s : p.series) {
    std::size_t points = 0;
    const std::string d = series_path(s, c, &points);
    o << "<path class=\"series\" data-points=\"" << points << "\" fill=\"none\" stroke=\""
      << s.color << "\" stroke-width=\"" << px(s.width)
      << "\" stroke-linejoin=\"round\" stroke-linecap=\"round\" d=\"" << d << "\"/>\n";
  }
}

void write_markers(std::ostringstream& o, const Plot& p, const Canvas& c) {
  const double pw = c.pw, ph = c.ph;
  int vertical_labels = 0;  // each vertical marker's label one row lower: no overlap
  // Marker labels get a white halo (stroke painted under the fill) to stay legible over data.
  const char* halo = " stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\"";
  for (const Marker& m : p.markers) {
    if (!std::isfinite(m.value)) continue;
    if (m.vertical) {
      const double label_y = kTop + 14 + 15 * (vertical_labels++ % 4);
      const double x = c.cx(m.value);
      o << "<line class=\"marker\" x1=\"" << px(x) << "\" y1=\"" << px(kTop) << "\" x2=\"" << px(x)
        << "\" y2=\"" << px(kTop + ph) << "\" stroke=\"" << m.color
        << "\" stroke-width=\"1.5\" stroke-dasharray=\"5 3\"/>";
      // The label sits right of the line, or left of it in the right fifth of the plot.
      const bool left = x > kLeft + 0.8 * pw;
      o << "<text x=\"" << px(left ? x - 4 : x + 4) << "\" y=\"" << px(label_y) << "\" fill=\""
        << m.color << "\"" << halo << (left ? " text-anchor=\"end\"" : "") << ">"
        << xml_escape(m.label) << "</text>\n";
    } else {
      const double y = c.cy(m.value);  // label above the line, or below it at the top edge
      o << "<line class=\"marker\" x1=\"" << px(kLeft) << "\" y1=\"" << px(y) << "\" x2=\""
        << px(kLeft + pw) << "\" y2=\"" << px(y) << "\" stroke=\"" << m.color
        << "\" stroke-width=\"1.5\" stroke-dasharray=\"5 3\"/><text x=\"" << px(kLeft + pw - 4)
        << "\" y=\"" << px(y - 4 < kTop + 12 ? y + 14 : y - 4) << "\" fill=\"" << m.color << "\""
        << halo << " text-anchor=\"end\">" << xml_escape(m.label) << "</text>\n";
    }
  }
}

}  // namespace

std::string svg_plot(const Plot& p) {
  if (p.width < 200 || p.height < 200) {
    throw InvalidArgument("svg_plot: width and height must be >= 200 px");
  }
  bool any_data = false;
  const Canvas c = make_canvas(p, &any_data);
  const std::string clip = p.id + "-clip";

  std::ostringstream o;
  write_header(o, p, c, clip);
  write_legend(o, p);
  write_axes(o, p, c);
  // Data, clipped to the plot area: bands under the series, markers over them.
  o << "<g clip-path=\"url(#" << xml_escape(clip) << ")\">\n";
  write_bands(o, p, c);
  write_series(o, p, c);
  write_markers(o, p, c);
  o << "</g>\n";
  if (!any_data) {
    o << "<text x=\"" << px(kLeft + c.pw / 2) << "\" y=\"" << px(kTop + c.ph / 2)
      << "\" text-anchor=\"middle\" fill=\"#999999\">no data</text>\n";
  }
  o << "<rect class=\"frame\" x=\"" << px(kLeft) << "\" y=\"" << px(kTop) << "\" width=\""
    << px(c.pw) << "\" height=\"" << px(c.ph) << "\" fill=\"none\" stroke=\"#333333\"/>\n";
  o << "</svg>\n";
  return o.str();
}

}  // namespace axxb::report
