#include "rotorkit/plot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace rk {

namespace {

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

// A spread below this fraction of the values is round-off: the axis treats it as a constant.
constexpr double round_off = 1e-9;

// Half of hi - lo: finite for any finite lo and hi, where hi - lo may overflow.
double half_span(double lo, double hi) { return hi / 2 - lo / 2; }

// Whether [lo, hi] is too narrow to divide: empty or reversed, a constant, a spread at round-off of
// its values, or one below the smallest normal double (a step could not move past the values).
bool degenerate(double lo, double hi) {
  const double h = half_span(lo, hi);
  return !(std::isfinite(h) && h >= std::numeric_limits<double>::min() && h > 0.5 * round_off * std::max(std::abs(lo), std::abs(hi)));
}

// An axis over the finite data range [lo, hi] (lo > hi: no data), ready to draw: no data gives
// [0, 1]; a degenerate range is widened to its middle +- half its magnitude (at least +- 0.5); then
// `pad` of the span is added at both ends, staying within the finite doubles. `at(v)` maps a
// value to [0, 1] without overflow.
struct Axis {
  double lo = 0.0, hi = 1.0;
  Axis(double data_lo, double data_hi, double pad) {
    if (!(std::isfinite(data_lo) && std::isfinite(data_hi) && data_lo <= data_hi)) return;
    lo = data_lo, hi = data_hi;
    if (degenerate(lo, hi)) {
      const double mid = lo / 2 + hi / 2, w = 0.5 * std::max(1.0, std::abs(mid));
      lo = mid - w, hi = mid + w;
    }
    const double h = half_span(lo, hi), big = std::numeric_limits<double>::max();
    lo = std::max(lo - 2 * pad * h, -big), hi = std::min(hi + 2 * pad * h, big);
  }
  double at(double v) const { return (v / 2 - lo / 2) / half_span(lo, hi); }
};

// "Nice" tick positions covering [lo, hi] (1, 2 or 5 times a power of ten apart, at most 64): none
// for a range that is not finite, only lo for a degenerate one.
std::vector<double> ticks(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {};
  if (degenerate(lo, hi)) return {lo};
  const double h = half_span(lo, hi);  // the span is 2 h, which may not be a finite double
  double step = std::pow(10.0, std::floor(std::log10(h / 2.5)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (h / (m * step) <= 3) {
      step *= m;
      break;
    }
  // Counted from the first multiple of the step, so no step is lost to round-off of a running sum.
  const double first = std::ceil(lo / step);
  std::vector<double> out;
  for (int k = 0; k < 64; ++k) {
    const double t = (first + k) * step;
    if (!(t - hi <= 2 * round_off * h)) break;
    out.push_back(std::abs(t) < 2e-12 * h ? 0.0 : t);
  }
  return out;
}

// A tick label with the digits that tell ticks `step` apart (1e6 + 0.01 is not "1e+06").
std::string label(double t, double step) {
  const double digits = std::ceil(std::log10(std::max(std::abs(t), step) / step)) + 1;
  return fmt::format("{:.{}g}", t, static_cast<int>(std::clamp(std::isfinite(digits) ? digits : 6.0, 6.0, 17.0)));
}

// The labels of a tick list (the step read from its first two ticks).
std::vector<std::string> labels(const std::vector<double>& ts) {
  const double step = ts.size() > 1 ? ts[1] - ts[0] : 0.0;
  std::vector<std::string> out;
  for (double t : ts) out.push_back(step > 0 ? label(t, step) : fmt::format("{:g}", t));
  return out;
}

}  // namespace

std::string Plot::svg() const {
  const double W = 720, H = 480, left = 80, right = 170, top = 40, bottom = 60;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series)
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]), y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
  const Axis ax(x0, x1, 0.0), ay(y0, y1, 0.05);
  auto X = [&](double x) { return left + ax.at(x) * (W - left - right); };
  auto Y = [&](double y) { return H - bottom - ay.at(y) * (H - top - bottom); };
  static const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#17becf", "#bcbd22"};

  std::string out = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" font-family=\"sans-serif\" font-size=\"12\">\n"
      "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      "<text x=\"{2}\" y=\"24\" font-size=\"15\" text-anchor=\"middle\">{3}</text>\n",
      W, H, (left + W - right) / 2, escape(title));
  const auto tx = ticks(ax.lo, ax.hi), ty = ticks(ay.lo, ay.hi);
  const auto lx = labels(tx), ly = labels(ty);
  for (std::size_t i = 0; i < tx.size(); ++i)
    out += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"#ddd\"/><text x=\"{0:.1f}\" y=\"{3}\" text-anchor=\"middle\">{4}</text>\n",
                       X(tx[i]), top, H - bottom, H - bottom + 16, lx[i]);
  for (std::size_t i = 0; i < ty.size(); ++i)
    out += fmt::format("<line x1=\"{0}\" y1=\"{1:.1f}\" x2=\"{2}\" y2=\"{1:.1f}\" stroke=\"#ddd\"/><text x=\"{3}\" y=\"{4:.1f}\" text-anchor=\"end\">{5}</text>\n",
                       left, Y(ty[i]), W - right, left - 6, Y(ty[i]) + 4, ly[i]);
  out += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n", left, top, W - left - right, H - top - bottom);
  out += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", (left + W - right) / 2, H - 18, escape(xlabel));
  out += fmt::format("<text x=\"18\" y=\"{0}\" text-anchor=\"middle\" transform=\"rotate(-90 18 {0})\">{1}</text>\n", (top + H - bottom) / 2, escape(ylabel));
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    const char* color = colors[k % 10];
    std::string pts;
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) pts += fmt::format("{:.2f},{:.2f} ", X(s.x[i]), Y(s.y[i]));
    if (s.markers) {
      for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
        if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
          out += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"2.5\" fill=\"{}\"/>\n", X(s.x[i]), Y(s.y[i]), color);
    } else {
      out += fmt::format("<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\"{} points=\"{}\"/>\n", color,
                         s.dashed ? " stroke-dasharray=\"5,4\"" : "", pts);
    }
    double ly = top + 14 + 18 * k;
    out += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"{3}\" stroke-width=\"2\"{4}/><text x=\"{5}\" y=\"{6}\">{7}</text>\n",
                       W - right + 10, ly, W - right + 30, color, s.dashed ? " stroke-dasharray=\"5,4\"" : "", W - right + 36, ly + 4,
                       escape(s.name));
  }
  return out + "</svg>\n";
}

// Viridis through five of its colours, t in [0, 1].
static std::string colour(double t) {
  static const double stops[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 4;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  int c[3];
  for (int k = 0; k < 3; ++k) c[k] = static_cast<int>(std::lround(stops[i][k] + f * (stops[i + 1][k] - stops[i][k])));
  return fmt::format("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]);
}

std::string DiskMap::svg() const {
  const double W = 720, H = 480, cx = 270, cy = 250, R = 190, bar_x = 560, bar_top = 60, bar_h = 360, bar_w = 22;
  // Cells whose place is not finite are not drawn; a value that is not finite is drawn grey.
  auto placed = [](const DiskCell& c) { return std::isfinite(c.r0) && std::isfinite(c.r1) && std::isfinite(c.psi0) && std::isfinite(c.psi1); };
  double rmax = 0, v0 = std::numeric_limits<double>::infinity(), v1 = -v0;
  for (const auto& c : cells) {
    if (!placed(c)) continue;
    rmax = std::max(rmax, std::max(std::abs(c.r0), std::abs(c.r1)));
    if (std::isfinite(c.value)) v0 = std::min(v0, c.value), v1 = std::max(v1, c.value);
  }
  if (!(rmax > 0)) rmax = 1;
  const Axis av(v0, v1, 0.0);
  const double dir = direction < 0 ? -1.0 : 1.0;
  // psi = 0 at the bottom, growing counter-clockwise on the page for dir = 1 (page y points down).
  auto point = [&](double r, double psi) {
    return fmt::format("{:.2f},{:.2f}", cx + dir * R * r / rmax * std::sin(psi), cy + R * r / rmax * std::cos(psi));
  };
  std::string out = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" font-family=\"sans-serif\" font-size=\"12\">\n"
      "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      "<text x=\"{2}\" y=\"24\" font-size=\"15\" text-anchor=\"middle\">{3}</text>\n",
      W, H, W / 2, escape(title));
  out += "<g stroke=\"none\">\n";
  for (const auto& c : cells) {
    if (!placed(c)) continue;
    // The cell's outline: its outer arc, then its inner arc back, in steps of at most 3 degrees
    // (a cell over more than a turn is drawn with a turn's 120 steps).
    const int n = static_cast<int>(std::clamp(std::ceil(std::abs(c.psi1 / 2 - c.psi0 / 2) / (1.5 * std::acos(-1.0) / 180.0)), 1.0, 120.0));
    std::string pts;
    for (int k = 0; k <= n; ++k) pts += point(c.r1, std::lerp(c.psi0, c.psi1, static_cast<double>(k) / n)) + " ";
    for (int k = n; k >= 0; --k) pts += point(c.r0, std::lerp(c.psi0, c.psi1, static_cast<double>(k) / n)) + " ";
    const std::string fill = std::isfinite(c.value) ? colour(av.at(c.value)) : std::string("#cccccc");
    out += fmt::format("<polygon class=\"cell\" points=\"{}\" fill=\"{}\" stroke=\"{}\" stroke-width=\"0.3\"/>\n", pts, fill, fill);
  }
  out += "</g>\n";
  out += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"none\" stroke=\"black\"/>\n", cx, cy, R);
  // Azimuth labels.
  for (int k = 0; k < 4; ++k) {
    const double psi = k * std::acos(-1.0) / 2;
    const double x = cx + dir * (R + 18) * std::sin(psi), y = cy + (R + 18) * std::cos(psi) + 4;
    static const char* names[] = {"0 (aft)", "90", "180", "270"};
    const char* anchor = k % 2 == 0 ? "middle" : (dir * std::sin(psi) > 0 ? "start" : "end");
    out += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"{}\">{} deg</text>\n", x - (k % 2 ? 12 * dir * std::sin(psi) : 0.0), y, anchor, names[k]);
  }
  out += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">psi in the rotation direction, r to {:g}</text>\n", cx, H - 8, rmax);
  // Colour bar: 64 bands, low at the bottom.
  const int bands = 64;
  for (int k = 0; k < bands; ++k)
    out += fmt::format("<rect class=\"bar\" x=\"{}\" y=\"{:.2f}\" width=\"{}\" height=\"{:.2f}\" fill=\"{}\"/>\n", bar_x,
                       bar_top + bar_h * (bands - 1 - k) / bands, bar_w, bar_h / bands + 0.5, colour((k + 0.5) / bands));
  out += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n", bar_x, bar_top, bar_w, bar_h);
  const auto tv = ticks(av.lo, av.hi);
  const auto lv = labels(tv);
  for (std::size_t i = 0; i < tv.size(); ++i) {
    const double y = bar_top + bar_h * (1 - av.at(tv[i]));
    out += fmt::format("<line x1=\"{0}\" y1=\"{1:.1f}\" x2=\"{2}\" y2=\"{1:.1f}\" stroke=\"black\"/><text x=\"{3}\" y=\"{4:.1f}\">{5}</text>\n",
                       bar_x + bar_w, y, bar_x + bar_w + 5, bar_x + bar_w + 8, y + 4, lv[i]);
  }
  out += fmt::format("<text x=\"{0}\" y=\"{1}\" text-anchor=\"middle\" transform=\"rotate(-90 {0} {1})\">{2}</text>\n", bar_x - 12,
                     bar_top + bar_h / 2, escape(label));
  return out + "</svg>\n";
}

}  // namespace rk
