#include "qHSSForcePlot.h"

#include <QPainter>
#include <QPainterPath>

#include <algorithm>
#include <cmath>

qHSSForcePlot::qHSSForcePlot(QWidget* parent)
  : QWidget(parent)
{
  this->setMinimumHeight(140);
  this->setAutoFillBackground(true);
}

void qHSSForcePlot::addSample(double t, const double raw[3], const double sent[3])
{
  Sample s{ t, { raw[0], raw[1], raw[2] }, { sent[0], sent[1], sent[2] } };
  this->Samples.push_back(s);
  while (!this->Samples.empty() && this->Samples.front().T < t - this->Window)
  {
    this->Samples.pop_front();
  }
  this->update();
}

void qHSSForcePlot::clear()
{
  this->Samples.clear();
  this->update();
}

void qHSSForcePlot::paintEvent(QPaintEvent*)
{
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  p.fillRect(this->rect(), QColor(25, 28, 36));
  const QRectF area(45, 10, this->width() - 55, this->height() - 30);
  double range = 1.2 * this->Limit;
  for (const Sample& s : this->Samples)
  {
    for (int k = 0; k < 3; ++k)
    {
      if (std::isfinite(s.Raw[k]))
      {
        range = std::max(range, 1.05 * std::fabs(s.Raw[k]));
      }
    }
  }
  const double t1 = this->Samples.empty() ? this->Window : this->Samples.back().T;
  const double t0 = t1 - this->Window;
  auto X = [&](double t) { return area.left() + (t - t0) / this->Window * area.width(); };
  auto Y = [&](double f) { return area.center().y() - f / range * 0.5 * area.height(); };

  p.setPen(QColor(90, 90, 100));
  p.drawRect(area);
  p.drawLine(QPointF(area.left(), Y(0)), QPointF(area.right(), Y(0)));
  QPen limitPen(QColor(200, 60, 60), 1, Qt::DashLine);
  p.setPen(limitPen);
  p.drawLine(QPointF(area.left(), Y(this->Limit)), QPointF(area.right(), Y(this->Limit)));
  p.drawLine(QPointF(area.left(), Y(-this->Limit)), QPointF(area.right(), Y(-this->Limit)));
  p.setPen(QColor(200, 200, 200));
  p.drawText(QPointF(2, Y(range) + 10), QString::asprintf("%.1f N", range));
  p.drawText(QPointF(2, Y(-range)), QString::asprintf("%.1f N", -range));
  p.drawText(QPointF(area.left(), this->height() - 4),
    QString::asprintf(
      "last %.0f s   dashed: before the force filter, solid: sent to the device", this->Window));

  const QColor colours[3] = { QColor(230, 80, 80), QColor(90, 200, 90), QColor(90, 140, 240) };
  for (int pass = 0; pass < 2; ++pass)
  {
    for (int k = 0; k < 3; ++k)
    {
      QPainterPath path;
      bool first = true;
      for (const Sample& s : this->Samples)
      {
        const double f = pass == 0 ? s.Raw[k] : s.Sent[k];
        const QPointF pt(X(s.T), Y(std::isfinite(f) ? f : 0.0));
        if (first)
        {
          path.moveTo(pt);
          first = false;
        }
        else
        {
          path.lineTo(pt);
        }
      }
      p.setPen(QPen(colours[k], pass == 0 ? 1.0 : 2.0, pass == 0 ? Qt::DashLine : Qt::SolidLine));
      p.drawPath(path);
    }
  }
  const char* names[3] = { "fx", "fy", "fz" };
  for (int k = 0; k < 3; ++k)
  {
    p.setPen(colours[k]);
    p.drawText(QPointF(area.right() - 90 + 30 * k, area.top() + 14), names[k]);
  }
}
