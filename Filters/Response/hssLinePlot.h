// Line and scatter plots rasterised into a vtkImageData and written with
// vtkPNGWriter: no display needed (the response benchmark's figures). Axes
// with ticks and numbers, optional log scales, a title, axis labels and a
// legend in a built-in 5x7 pixel font (upper case, digits, . , - + / ( ) : = % _ * |).
#ifndef hssLinePlot_h
#define hssLinePlot_h

#include "hssFiltersResponseModule.h" // export macro

#include <deque>
#include <string>
#include <vector>

namespace hss::response
{
struct PlotSeries
{
  std::string Name;
  std::vector<double> X, Y;
  unsigned char Color[3] = { 0, 0, 0 };
  bool Lines = true;    ///< connect the points
  bool Markers = false; ///< draw a square at each point
};

struct Plot
{
  std::string Title, XLabel, YLabel;
  bool LogX = false, LogY = false;
  bool LegendLeft = false; ///< legend in the top-left corner instead of the top-right
  int Width = 900, Height = 560;
  std::deque<PlotSeries> Series; ///< a deque: references from Add() stay valid
  /// A series with a colour from a fixed palette (by index).
  PlotSeries& Add(const std::string& name, bool lines = true, bool markers = false);
};

/// Writes the plot as a PNG; false with a message (no data, cannot write).
HSSFILTERSRESPONSE_EXPORT bool WritePlotPNG(
  const Plot& plot, const std::string& file, std::string* error);
} // namespace hss::response

#endif
