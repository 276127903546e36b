// Live plot of the device force: x, y, z before the force filter (dashed)
// and as sent to the device (solid: after the filter and the safety
// envelope's clamp and gains) over the last seconds.
#ifndef qHSSForcePlot_h
#define qHSSForcePlot_h

#include <QWidget>

#include <deque>

class qHSSForcePlot : public QWidget
{
  Q_OBJECT
public:
  explicit qHSSForcePlot(QWidget* parent = nullptr);
  /// One sample at time t (s): the force before the filter and the force
  /// sent to the device (N).
  void addSample(double t, const double raw[3], const double sent[3]);
  void clear();
  void setWindowSeconds(double s) { this->Window = s; }
  /// Draws the device limit as dashed lines at +-limit.
  void setLimit(double limit) { this->Limit = limit; }
  QSize sizeHint() const override { return QSize(600, 180); }

protected:
  void paintEvent(QPaintEvent*) override;

private:
  struct Sample
  {
    double T;
    double Raw[3];
    double Sent[3];
  };
  std::deque<Sample> Samples;
  double Window = 10.0;
  double Limit = 2.0;
};

#endif
