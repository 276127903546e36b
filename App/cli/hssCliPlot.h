// Line and scatter plots of the hss commands' figures (hss bench response,
// hss validate) drawn by VTK's charts (vtkChartXY with vtkPlotLine and
// vtkPlotPoints in a vtkContextView) rendered offscreen and written with
// vtkPNGWriter: linear or log axes with their tick labels, a title, axis
// titles and a legend. Rendering needs an X display (xvfb-run without one).
// Drawn only where the build asks VTK for ChartsCore, ViewsContext2D and
// RenderingContextOpenGL2 (HSS_BUILD_APP=ON); elsewhere (the ASan pass)
// WritePlotPNG fails with a message that says so.
#ifndef hssCliPlot_h
#define hssCliPlot_h

#include <deque>
#include <string>
#include <vector>

namespace hss::cli
{
struct PlotSeries
{
  std::string Name;
  std::vector<double> X, Y;
  unsigned char Color[3] = { 0, 0, 0 };
  bool Lines = true;    ///< connect the points
  bool Markers = false; ///< draw a marker at each point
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

/// True when this build can render plots (VTK's charts are linked).
bool CanPlot();

/// Writes the plot as a PNG; false with a message (no data, a non-positive
/// value on a log axis, no charts in this build, cannot render or write).
bool WritePlotPNG(const Plot& plot, const std::string& file, std::string* error);
} // namespace hss::cli

#endif
