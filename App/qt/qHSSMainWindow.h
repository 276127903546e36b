// The training window: the scene in a QVTKOpenGLNativeWidget, the response
// options and force filter settings, the live force plot, the status line
// (physics rate and step, haptic rate, jitter and contact-model age, render
// rate, contacts), training metrics. The window renders the physics thread's
// newest snapshot from a 16 ms timer; it never steps the physics itself.
#ifndef qHSSMainWindow_h
#define qHSSMainWindow_h

#include "hssAppView.h"
#include "hssSessionScript.h"
#include "hssTrainingSession.h"

#include "vtkSmartPointer.h"

#include <QElapsedTimer>
#include <QMainWindow>

#include <memory>
#include <string>
#include <vector>

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QTimer;
class QVTKOpenGLNativeWidget;
class qHSSForcePlot;
class vtkGenericOpenGLRenderWindow;
class vtkHSSToolRepresentation;
class vtkHSSToolWidget;
class vtkRenderer;

class qHSSMainWindow : public QMainWindow
{
  Q_OBJECT
public:
  /// Takes a set-up session (scene loaded, device open).
  explicit qHSSMainWindow(hss::app::TrainingSession* session, QWidget* parent = nullptr);
  ~qHSSMainWindow() override;

  /// Starts the haptic loop, the physics thread and the display timer.
  void start();
  /// Closes the window after `frames` frames, saving the 3D view to `screenshot` if given.
  void quitAfter(int frames, const std::string& screenshot);
  /// A figure7 scene: this session is panel (a), `others` panels (b) and (c)
  /// (hssFigure7.h), side by side and labelled; the mouse drives all three.
  void showFigure7(const std::vector<hss::app::TrainingSession*>& others);
  /// --shadows on: the instrument's shadow on the tissue (hssViewShadows.h).
  void enableShadows() { this->View.EnableShadows(); }
  /// --record FILE: every frame's device pose, instrument and jaw as a
  /// session script (hssSessionScript.h); false with a message.
  bool record(const std::string& path, std::string& error);

public slots:
  void step();
  void applyOptions();
  void finishSession();
  void resetSession();
  void openScene(const QString& path);

  /// The virtual device's position follows the tool handle (world center).
  void toolMoved(const double center[3]);

private:
  std::string statusText() const;

  hss::app::TrainingSession* Session;
  hss::app::AppView View;
  /// Figure 7's other panels: their sessions (not owned) and views.
  std::vector<hss::app::TrainingSession*> Others;
  std::vector<std::unique_ptr<hss::app::AppView>> OtherViews;
  QVTKOpenGLNativeWidget* VTKWidget = nullptr;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> Window;
  vtkSmartPointer<vtkRenderer> Renderer;
  vtkSmartPointer<vtkHSSToolWidget> ToolWidget;
  vtkSmartPointer<vtkHSSToolRepresentation> ToolRep;
  qHSSForcePlot* Plot = nullptr;
  QComboBox* Deformation = nullptr;
  QComboBox* Feedback = nullptr;
  QComboBox* Instrument = nullptr;
  hss::app::SessionWriter Recorder;
  bool JawClosed = false;
  QDoubleSpinBox* Threshold = nullptr;
  QDoubleSpinBox* CommonForce = nullptr;
  QLabel* Status = nullptr;
  QLabel* MetricsLabel = nullptr;
  QLabel* FailureLabel = nullptr;
  bool FailureShown = false;
  QTimer* Timer = nullptr;
  QElapsedTimer Clock;
  double LastT = 0;
  double RateHz = 0;
  int Frames = 0;
  int QuitAfterFrames = 0;
  std::string QuitScreenshot;
};

#endif
