#include "hssLinePlot.h"

#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>

namespace hss::response
{
namespace
{
const std::map<char, std::array<unsigned char, 7>>& Font()
{
  static const std::map<char, std::array<unsigned char, 7>> glyphs = {
    { '%', { 0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03 } },
    { '(', { 0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02 } },
    { ')', { 0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08 } },
    { '*', { 0x00, 0x04, 0x15, 0x0e, 0x15, 0x04, 0x00 } },
    { '+', { 0x00, 0x04, 0x04, 0x1f, 0x04, 0x04, 0x00 } },
    { ',', { 0x00, 0x00, 0x00, 0x00, 0x0c, 0x04, 0x08 } },
    { '-', { 0x00, 0x00, 0x00, 0x1f, 0x00, 0x00, 0x00 } },
    { '.', { 0x00, 0x00, 0x00, 0x00, 0x00, 0x0c, 0x0c } },
    { '/', { 0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00 } },
    { '0', { 0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e } },
    { '1', { 0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e } },
    { '2', { 0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f } },
    { '3', { 0x1f, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0e } },
    { '4', { 0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02 } },
    { '5', { 0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e } },
    { '6', { 0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e } },
    { '7', { 0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08 } },
    { '8', { 0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e } },
    { '9', { 0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c } },
    { ':', { 0x00, 0x0c, 0x0c, 0x00, 0x0c, 0x0c, 0x00 } },
    { '=', { 0x00, 0x00, 0x1f, 0x00, 0x1f, 0x00, 0x00 } },
    { 'A', { 0x0e, 0x11, 0x11, 0x1f, 0x11, 0x11, 0x11 } },
    { 'B', { 0x1e, 0x11, 0x11, 0x1e, 0x11, 0x11, 0x1e } },
    { 'C', { 0x0e, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0e } },
    { 'D', { 0x1e, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1e } },
    { 'E', { 0x1f, 0x10, 0x10, 0x1e, 0x10, 0x10, 0x1f } },
    { 'F', { 0x1f, 0x10, 0x10, 0x1e, 0x10, 0x10, 0x10 } },
    { 'G', { 0x0e, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0f } },
    { 'H', { 0x11, 0x11, 0x11, 0x1f, 0x11, 0x11, 0x11 } },
    { 'I', { 0x0e, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0e } },
    { 'J', { 0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0c } },
    { 'K', { 0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11 } },
    { 'L', { 0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1f } },
    { 'M', { 0x11, 0x1b, 0x15, 0x15, 0x11, 0x11, 0x11 } },
    { 'N', { 0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11 } },
    { 'O', { 0x0e, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0e } },
    { 'P', { 0x1e, 0x11, 0x11, 0x1e, 0x10, 0x10, 0x10 } },
    { 'Q', { 0x0e, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0d } },
    { 'R', { 0x1e, 0x11, 0x11, 0x1e, 0x14, 0x12, 0x11 } },
    { 'S', { 0x0f, 0x10, 0x10, 0x0e, 0x01, 0x01, 0x1e } },
    { 'T', { 0x1f, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04 } },
    { 'U', { 0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0e } },
    { 'V', { 0x11, 0x11, 0x11, 0x11, 0x11, 0x0a, 0x04 } },
    { 'W', { 0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0a } },
    { 'X', { 0x11, 0x11, 0x0a, 0x04, 0x0a, 0x11, 0x11 } },
    { 'Y', { 0x11, 0x11, 0x0a, 0x04, 0x04, 0x04, 0x04 } },
    { 'Z', { 0x1f, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1f } },
    { '_', { 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1f } },
    { '|', { 0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04 } },
  };
  return glyphs;
}

struct Canvas
{
  int W, H;
  std::vector<unsigned char> Rgb;
  Canvas(int w, int h)
    : W(w)
    , H(h)
    , Rgb(static_cast<size_t>(3 * w * h), 255)
  {
  }
  void Set(int x, int y, const unsigned char c[3])
  {
    if (x < 0 || y < 0 || x >= this->W || y >= this->H)
      return;
    unsigned char* p = &this->Rgb[3 * (static_cast<size_t>(y) * this->W + x)];
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
  }
  void Line(double x0, double y0, double x1, double y1, const unsigned char c[3], int width = 1)
  {
    const int steps = static_cast<int>(std::ceil(std::max(std::fabs(x1 - x0), std::fabs(y1 - y0))));
    for (int s = 0; s <= std::max(steps, 0); ++s)
    {
      const double t = steps > 0 ? static_cast<double>(s) / steps : 0.0;
      const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0)));
      const int y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
      for (int dx = 0; dx < width; ++dx)
        for (int dy = 0; dy < width; ++dy)
          this->Set(x + dx - width / 2, y + dy - width / 2, c);
    }
  }
  /// Text with its top-left corner at (x, y); scale 1 or 2. Returns the width.
  int Text(int x, int y, const std::string& s, const unsigned char c[3], int scale = 1,
    bool vertical = false)
  {
    int pen = 0;
    for (char ch : s)
    {
      const char u = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
      auto it = Font().find(u);
      if (it != Font().end())
      {
        for (int row = 0; row < 7; ++row)
          for (int col = 0; col < 5; ++col)
            if (it->second[row] & (1 << (4 - col)))
              for (int a = 0; a < scale; ++a)
                for (int b = 0; b < scale; ++b)
                {
                  const int px = pen + col * scale + a, py = row * scale + b;
                  if (vertical)
                    this->Set(x + py, y - px, c);
                  else
                    this->Set(x + px, y + py, c);
                }
      }
      pen += 6 * scale;
    }
    return pen;
  }
};

std::string Number(double v)
{
  char buf[32];
  if (v == 0)
    return "0";
  const double a = std::fabs(v);
  if (a >= 1e4 || a < 1e-3)
    std::snprintf(buf, sizeof(buf), "%.0e", v);
  else
    std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}

/// Nice tick positions over [lo, hi] (in plot space: log10 for log axes).
std::vector<double> Ticks(double lo, double hi, bool log)
{
  std::vector<double> t;
  if (log)
  {
    // decades, and 2x / 5x between them when the range is under two decades
    const bool fine = hi - lo < 2;
    for (double e = std::floor(lo); e <= hi + 1e-9; e += 1)
      for (double m : { 1.0, 2.0, 5.0 })
      {
        const double v = e + std::log10(m);
        if ((m == 1.0 || fine) && v >= lo - 1e-9 && v <= hi + 1e-9)
          t.push_back(v);
      }
    if (t.size() > 8)
    {
      std::vector<double> thin;
      const int every = static_cast<int>((t.size() + 7) / 8);
      for (size_t i = 0; i < t.size(); i += every)
        thin.push_back(t[i]);
      t.swap(thin);
    }
    return t;
  }
  const double span = hi - lo;
  const double raw = span / 6;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : { 1.0, 2.0, 5.0, 10.0 })
    if (m * mag >= raw)
    {
      step = m * mag;
      break;
    }
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step)
    t.push_back(std::fabs(v) < 1e-12 * step ? 0.0 : v);
  return t;
}
} // namespace

PlotSeries& Plot::Add(const std::string& name, bool lines, bool markers)
{
  static const unsigned char palette[8][3] = { { 31, 119, 180 }, { 214, 39, 40 }, { 44, 160, 44 },
    { 255, 127, 14 }, { 148, 103, 189 }, { 140, 86, 75 }, { 23, 190, 207 }, { 127, 127, 127 } };
  PlotSeries s;
  s.Name = name;
  s.Lines = lines;
  s.Markers = markers;
  const auto& c = palette[this->Series.size() % 8];
  std::copy(c, c + 3, s.Color);
  this->Series.push_back(s);
  return this->Series.back();
}

bool WritePlotPNG(const Plot& plot, const std::string& file, std::string* error)
{
  auto fail = [&](const std::string& m)
  {
    if (error)
      *error = m;
    return false;
  };
  auto tx = [&](double v) { return plot.LogX ? std::log10(v) : v; };
  auto ty = [&](double v) { return plot.LogY ? std::log10(v) : v; };
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const PlotSeries& s : plot.Series)
    for (size_t i = 0; i < s.X.size() && i < s.Y.size(); ++i)
    {
      const double x = tx(s.X[i]), y = ty(s.Y[i]);
      if (!std::isfinite(x) || !std::isfinite(y))
        continue;
      x0 = std::min(x0, x), x1 = std::max(x1, x);
      y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  if (!(x0 <= x1) || !(y0 <= y1))
    return fail("plot '" + plot.Title + "' has no finite point to draw");
  if (x1 - x0 <= 0)
    x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 <= 0)
    y0 -= 0.5, y1 += 0.5;
  const double padY = 0.05 * (y1 - y0), padX = 0.03 * (x1 - x0);
  y0 -= padY, y1 += padY;
  x0 -= padX, x1 += padX;
  Canvas cv(plot.Width, plot.Height);
  const int left = 90, right = 20, top = 50, bottom = 60;
  const int pw = plot.Width - left - right, ph = plot.Height - top - bottom;
  auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * pw; };
  auto py = [&](double y) { return top + ph - (y - y0) / (y1 - y0) * ph; };
  const unsigned char black[3] = { 0, 0, 0 }, grey[3] = { 220, 220, 220 };
  for (double t : Ticks(x0, x1, plot.LogX))
  {
    cv.Line(px(t), top, px(t), top + ph, grey);
    cv.Line(px(t), top + ph, px(t), top + ph + 5, black);
    const std::string label = Number(plot.LogX ? std::pow(10.0, t) : t);
    cv.Text(
      static_cast<int>(px(t)) - 3 * static_cast<int>(label.size()), top + ph + 9, label, black);
  }
  for (double t : Ticks(y0, y1, plot.LogY))
  {
    cv.Line(left, py(t), left + pw, py(t), grey);
    cv.Line(left - 5, py(t), left, py(t), black);
    const std::string label = Number(plot.LogY ? std::pow(10.0, t) : t);
    cv.Text(
      left - 8 - 6 * static_cast<int>(label.size()), static_cast<int>(py(t)) - 3, label, black);
  }
  cv.Line(left, top, left, top + ph, black);
  cv.Line(left, top + ph, left + pw, top + ph, black);
  for (const PlotSeries& s : plot.Series)
  {
    bool havePrev = false;
    double qx = 0, qy = 0;
    for (size_t i = 0; i < s.X.size() && i < s.Y.size(); ++i)
    {
      const double x = tx(s.X[i]), y = ty(s.Y[i]);
      if (!std::isfinite(x) || !std::isfinite(y))
      {
        havePrev = false;
        continue;
      }
      const double ax = px(x), ay = py(y);
      if (s.Lines && havePrev)
        cv.Line(qx, qy, ax, ay, s.Color, 2);
      if (s.Markers)
        for (int a = -3; a <= 3; ++a)
          for (int b = -3; b <= 3; ++b)
            cv.Set(static_cast<int>(ax) + a, static_cast<int>(ay) + b, s.Color);
      qx = ax, qy = ay, havePrev = true;
    }
  }
  cv.Text(left, 14, plot.Title, black, 2);
  cv.Text(
    left + pw / 2 - 3 * static_cast<int>(plot.XLabel.size()), plot.Height - 22, plot.XLabel, black);
  cv.Text(12, top + ph / 2 + 3 * static_cast<int>(plot.YLabel.size()), plot.YLabel, black, 1, true);
  int ly = top + 8;
  for (const PlotSeries& s : plot.Series)
  {
    const int lx =
      plot.LegendLeft ? left + 12 : left + pw - 12 - 6 * static_cast<int>(s.Name.size()) - 24;
    cv.Line(lx, ly + 3, lx + 18, ly + 3, s.Color, 3);
    cv.Text(lx + 24, ly, s.Name, black);
    ly += 12;
  }
  vtkNew<vtkImageData> image;
  image->SetDimensions(plot.Width, plot.Height, 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* dst = static_cast<unsigned char*>(image->GetScalarPointer());
  for (int y = 0; y < plot.Height; ++y) // VTK images start at the bottom row
    std::copy_n(&cv.Rgb[3 * static_cast<size_t>(plot.Height - 1 - y) * plot.Width], 3 * plot.Width,
      dst + 3 * static_cast<size_t>(y) * plot.Width);
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(file.c_str());
  writer->SetInputData(image);
  writer->Write();
  if (writer->GetErrorCode() != 0)
    return fail("cannot write " + file);
  return true;
}
} // namespace hss::response
