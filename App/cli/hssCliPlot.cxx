#include "hssCliPlot.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#ifdef HSS_CLI_CHARTS
#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>
#endif

namespace hss::cli
{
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

#ifdef HSS_CLI_CHARTS
bool CanPlot()
{
  return true;
}

bool WritePlotPNG(const Plot& plot, const std::string& file, std::string* error)
{
  auto fail = [&](const std::string& why)
  {
    if (error)
    {
      *error = file + ": " + why;
    }
    return false;
  };
  // The charts render through an X window (offscreen on it): without a
  // display VTK would crash in XSync, so say so instead.
  const char* display = std::getenv("DISPLAY");
  if (!display || !display[0])
  {
    return fail("no X display (DISPLAY is unset) to render the plot: run under xvfb-run, or "
                "leave out --png");
  }
  size_t points = 0;
  for (const PlotSeries& s : plot.Series)
  {
    if (s.X.size() != s.Y.size())
    {
      return fail("series '" + s.Name + "' has " + std::to_string(s.X.size()) + " x and " +
        std::to_string(s.Y.size()) + " y values");
    }
    for (size_t i = 0; i < s.X.size(); ++i)
    {
      if (!std::isfinite(s.X[i]) || !std::isfinite(s.Y[i]) || (plot.LogX && s.X[i] <= 0) ||
        (plot.LogY && s.Y[i] <= 0))
      {
        return fail("series '" + s.Name + "' has a value a " +
          std::string(plot.LogX || plot.LogY ? "log " : "") + "axis cannot show");
      }
    }
    points += s.X.size();
  }
  if (points == 0)
  {
    return fail("no data to plot");
  }
  vtkNew<vtkContextView> view;
  view->GetRenderer()->SetBackground(1, 1, 1);
  vtkRenderWindow* window = view->GetRenderWindow();
  window->SetOffScreenRendering(1);
  window->SetSize(plot.Width, plot.Height);
  vtkNew<vtkChartXY> chart;
  view->GetScene()->AddItem(chart);
  chart->SetTitle(plot.Title);
  chart->GetTitleProperties()->SetFontSize(16);
  chart->SetShowLegend(true);
  chart->GetLegend()->SetHorizontalAlignment(
    plot.LegendLeft ? vtkChartLegend::LEFT : vtkChartLegend::RIGHT);
  chart->GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);
  chart->GetLegend()->GetLabelProperties()->SetFontSize(12);
  struct AxisSpec
  {
    int Which;
    const std::string& Title;
    bool Log;
  };
  double lo[2] = { INFINITY, INFINITY }, hi[2] = { -INFINITY, -INFINITY };
  for (const PlotSeries& s : plot.Series)
  {
    for (size_t i = 0; i < s.X.size(); ++i)
    {
      lo[0] = std::min(lo[0], s.X[i]), hi[0] = std::max(hi[0], s.X[i]);
      lo[1] = std::min(lo[1], s.Y[i]), hi[1] = std::max(hi[1], s.Y[i]);
    }
  }
  for (const AxisSpec& a : { AxisSpec{ vtkAxis::BOTTOM, plot.XLabel, plot.LogX },
         AxisSpec{ vtkAxis::LEFT, plot.YLabel, plot.LogY } })
  {
    vtkAxis* axis = chart->GetAxis(a.Which);
    // The data's range with a margin, and room above it for the legend.
    const int k = a.Which == vtkAxis::BOTTOM ? 0 : 1;
    const double top = k == 1 ? 0.35 : 0.05;
    if (a.Log)
    {
      const double span = std::max(std::log10(hi[k] / lo[k]), 0.3);
      axis->SetRange(lo[k] * std::pow(10.0, -0.05 * span), hi[k] * std::pow(10.0, top * span));
    }
    else
    {
      const double span = hi[k] > lo[k] ? hi[k] - lo[k] : std::max(std::fabs(hi[k]), 1.0);
      axis->SetRange(lo[k] - 0.05 * span, hi[k] + top * span);
    }
    axis->SetBehavior(vtkAxis::FIXED);
    axis->SetTitle(a.Title);
    axis->GetTitleProperties()->SetFontSize(14);
    axis->GetLabelProperties()->SetFontSize(12);
    axis->SetLogScale(a.Log);
    axis->SetGridVisible(true);
  }
  for (const PlotSeries& s : plot.Series)
  {
    if (s.X.empty())
    {
      continue;
    }
    vtkNew<vtkTable> table;
    vtkNew<vtkDoubleArray> x, y;
    x->SetName("x");
    y->SetName(s.Name.c_str());
    for (size_t i = 0; i < s.X.size(); ++i)
    {
      x->InsertNextValue(s.X[i]);
      y->InsertNextValue(s.Y[i]);
    }
    table->AddColumn(x);
    table->AddColumn(y);
    // vtkPlotLine for connected series (it is a vtkPlotPoints: markers too),
    // vtkPlotPoints alone for scatter.
    const bool line = s.Lines && s.X.size() > 1; // a line needs two points
    vtkPlot* p = chart->AddPlot(line ? vtkChart::LINE : vtkChart::POINTS);
    p->SetInputData(table, 0, 1);
    p->SetColor(s.Color[0], s.Color[1], s.Color[2], 255);
    p->SetWidth(line ? 2.0f : 1.0f);
    if (auto* pts = vtkPlotPoints::SafeDownCast(p))
    {
      pts->SetMarkerStyle(s.Markers || !line ? vtkPlotPoints::CIRCLE : vtkPlotPoints::NONE);
      pts->SetMarkerSize(7);
    }
  }
  window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(file.c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  if (writer->GetErrorCode() != 0)
  {
    return fail("cannot write the PNG");
  }
  return true;
}
#else
bool CanPlot()
{
  return false;
}

bool WritePlotPNG(const Plot&, const std::string& file, std::string* error)
{
  if (error)
  {
    *error = file +
      ": this hss was built without VTK's charts (ChartsCore, ViewsContext2D, "
      "RenderingContextOpenGL2: configure with HSS_BUILD_APP=ON)";
  }
  return false;
}
#endif
} // namespace hss::cli
