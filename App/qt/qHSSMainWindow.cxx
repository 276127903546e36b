#include "qHSSMainWindow.h"

#include "qHSSForcePlot.h"

#include "hssExcisionTracker.h"
#include "hssFigure7.h"
#include "hssSceneController.h"
#include "hssSimulation.h"

#include "QVTKOpenGLNativeWidget.h"
#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkGenericOpenGLRenderWindow.h"
#include "vtkHSSToolRepresentation.h"
#include "vtkHSSToolWidget.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkProperty.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkRenderer.h"
#include "vtkWindowToImageFilter.h"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QCoreApplication>
#include <QDir>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QLabel>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QProcess>
#include <QPushButton>
#include <QShortcut>
#include <QStatusBar>
#include <QTimer>
#include <QVBoxLayout>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace
{
void OnToolMoved(vtkObject*, unsigned long, void* clientData, void* callData)
{
  // The haptic loop reads the new pose at its next tick, not at the next frame.
  static_cast<qHSSMainWindow*>(clientData)->toolMoved(static_cast<const double*>(callData));
}
} // namespace

qHSSMainWindow::qHSSMainWindow(hss::app::TrainingSession* session, QWidget* parent)
  : QMainWindow(parent)
  , Session(session)
{
  this->resize(1200, 860);

  this->VTKWidget = new QVTKOpenGLNativeWidget(this);
  this->Window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  this->Window->SetMultiSamples(0);
  this->VTKWidget->setRenderWindow(this->Window);
  this->Renderer = vtkSmartPointer<vtkRenderer>::New();
  this->Window->AddRenderer(this->Renderer);
  this->View.Build(this->Renderer, &session->Scene(), session->Device().MaxForce());
  this->setCentralWidget(this->VTKWidget);

  // The virtual device's handle: drag it with the left button, wheel to push.
  this->ToolRep = vtkSmartPointer<vtkHSSToolRepresentation>::New();
  this->ToolRep->SetRadius(1.15 * session->Scene().GetToolRadius());
  this->ToolRep->SetCenter(session->Scene().GetToolStart());
  this->ToolRep->SetPushStep(0.0005);
  // A wireframe handle around the simulated tool (which contact may hold back).
  this->ToolRep->GetProperty()->SetRepresentationToWireframe();
  this->ToolRep->GetSelectedProperty()->SetRepresentationToWireframe();
  const double* s = session->Scene().GetToolStart();
  this->ToolRep->SetWorkspaceBounds(
    s[0] - 0.1, s[0] + 0.1, s[1] - 0.1, s[1] + 0.1, s[2] - 0.1, s[2] + 0.1);
  this->ToolWidget = vtkSmartPointer<vtkHSSToolWidget>::New();
  this->ToolWidget->SetInteractor(this->Window->GetInteractor());
  this->ToolWidget->SetRepresentation(this->ToolRep);
  auto cb = vtkSmartPointer<vtkCallbackCommand>::New();
  cb->SetClientData(this);
  cb->SetCallback(OnToolMoved);
  this->ToolWidget->AddObserver(vtkCommand::InteractionEvent, cb);
  this->ToolWidget->SetEnabled(session->Device().IsVirtual() ? 1 : 0);

  // Response options and the force filter.
  auto* panel = new QWidget;
  auto* form = new QFormLayout(panel);
  const auto& o = session->Scene().GetOptions();
  this->Deformation = new QComboBox;
  this->Deformation->addItems({ "penalty", "contact", "spring" });
  this->Deformation->setCurrentText(QString::fromStdString(o.Deformation));
  this->Feedback = new QComboBox;
  this->Feedback->addItems({ "penalty", "deformable", "spring" });
  this->Feedback->setCurrentText(QString::fromStdString(o.Feedback));
  this->Threshold = new QDoubleSpinBox;
  this->Threshold->setRange(0.1, 20.0);
  this->Threshold->setSingleStep(0.1);
  this->Threshold->setSuffix(" N");
  this->Threshold->setValue(o.ForceThreshold);
  this->CommonForce = new QDoubleSpinBox;
  this->CommonForce->setRange(0.1, 100.0);
  this->CommonForce->setSingleStep(0.5);
  this->CommonForce->setSuffix(" N");
  this->CommonForce->setValue(o.CommonForce);
  // The instrument (switched live) and the grasper's jaws.
  this->Instrument = new QComboBox;
  this->Instrument->addItems({ "probe", "scalpel", "grasper" });
  this->Instrument->setCurrentText(QString::fromStdString(session->GuiInstrument()));
  auto* jaws = new QCheckBox("close the jaws (grasper)");
  form->addRow("instrument", this->Instrument);
  form->addRow(jaws);
  connect(this->Instrument, &QComboBox::currentTextChanged, this,
    [this](const QString& k) { this->Session->SetInstrument(k.toStdString()); });
  connect(jaws, &QCheckBox::toggled, this,
    [this](bool on)
    {
      this->JawClosed = on;
      this->Session->SetJaw(on);
    });
  form->addRow("deformation", this->Deformation);
  form->addRow("feedback", this->Feedback);
  form->addRow("filter threshold", this->Threshold);
  form->addRow("common force", this->CommonForce);
  auto* finish = new QPushButton("Finish session...");
  auto* reset = new QPushButton("Restart session");
  form->addRow(finish);
  form->addRow(reset);
  this->MetricsLabel = new QLabel;
  this->MetricsLabel->setWordWrap(true);
  form->addRow(this->MetricsLabel);
  this->FailureLabel = new QLabel;
  this->FailureLabel->setWordWrap(true);
  this->FailureLabel->setStyleSheet("color: #b00020; font-weight: bold");
  this->FailureLabel->hide();
  form->addRow(this->FailureLabel);
  auto* info = new QLabel(QString::fromStdString("device: " + session->DeviceDescription()));
  info->setWordWrap(true);
  form->addRow(info);
  for (const std::string& m : hss::app::DeviceSession::MissingParts())
  {
    auto* l = new QLabel(QString::fromStdString("not built: " + m));
    l->setWordWrap(true);
    form->addRow(l);
  }
  auto* dock = new QDockWidget("Response and force filter", this);
  dock->setWidget(panel);
  this->addDockWidget(Qt::RightDockWidgetArea, dock);
  connect(this->Deformation, &QComboBox::currentTextChanged, this, &qHSSMainWindow::applyOptions);
  connect(this->Feedback, &QComboBox::currentTextChanged, this, &qHSSMainWindow::applyOptions);
  connect(this->Threshold, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
    &qHSSMainWindow::applyOptions);
  connect(this->CommonForce, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
    &qHSSMainWindow::applyOptions);
  connect(finish, &QPushButton::clicked, this, &qHSSMainWindow::finishSession);
  connect(reset, &QPushButton::clicked, this, &qHSSMainWindow::resetSession);

  this->Plot = new qHSSForcePlot;
  this->Plot->setLimit(o.ForceThreshold);
  auto* plotDock = new QDockWidget("Device force (N)", this);
  plotDock->setWidget(this->Plot);
  this->addDockWidget(Qt::BottomDockWidgetArea, plotDock);

  // The laparoscope from the keyboard (scenes with a scope): Ctrl+arrows turn
  // it about its port, Ctrl+PgUp / PgDn insert and withdraw it.
  if (this->View.HasLaparoscope())
  {
    const struct
    {
      int Key;
      double Yaw, Pitch, Insertion;
    } keys[] = { { Qt::CTRL | Qt::Key_Left, -0.02, 0, 0 }, { Qt::CTRL | Qt::Key_Right, 0.02, 0, 0 },
      { Qt::CTRL | Qt::Key_Up, 0, 0.02, 0 }, { Qt::CTRL | Qt::Key_Down, 0, -0.02, 0 },
      { Qt::CTRL | Qt::Key_PageUp, 0, 0, 0.002 }, { Qt::CTRL | Qt::Key_PageDown, 0, 0, -0.002 } };
    for (const auto& k : keys)
    {
      auto* shortcut = new QShortcut(QKeySequence(k.Key), this);
      connect(shortcut, &QShortcut::activated, this,
        [this, k] { this->View.MoveScope(k.Yaw, k.Pitch, k.Insertion); });
    }
  }

  // The scene menu: every scene of Data/scenes; choosing one starts the app
  // again on it (the session's threads and meshes are the scene's).
  QMenu* scenes = this->menuBar()->addMenu("&Scene");
  const QString dir =
    QFileInfo(QString::fromStdString(hss::app::SceneController::DefaultSceneFile())).absolutePath();
  for (const QString& f : QDir(dir).entryList({ "*.json" }, QDir::Files, QDir::Name))
  {
    const QString path = dir + "/" + f;
    scenes->addAction(QFileInfo(f).baseName(), this, [this, path] { this->openScene(path); });
  }
  this->setWindowTitle(QString::fromStdString(
    "HSS training: " + session->Scene().GetSimulation().Settings().Task.Type + " (" +
    session->Scene().GetObjectName(0) + ", " + session->Scene().GetObjectName(1) + ")"));

  this->Status = new QLabel;
  this->statusBar()->addWidget(this->Status, 1);
  this->Timer = new QTimer(this);
  this->Timer->setTimerType(Qt::PreciseTimer);
  connect(this->Timer, &QTimer::timeout, this, &qHSSMainWindow::step);
}

qHSSMainWindow::~qHSSMainWindow()
{
  this->Session->Stop();
  for (hss::app::TrainingSession* other : this->Others)
    other->Stop();
}

void qHSSMainWindow::showFigure7(const std::vector<hss::app::TrainingSession*>& others)
{
  hss::app::PlaceFigure7Panel(this->Renderer, 0);
  for (size_t k = 0; k < others.size() && k + 1 < hss::app::Figure7Panels; ++k)
  {
    auto renderer = vtkSmartPointer<vtkRenderer>::New();
    this->Window->AddRenderer(renderer);
    auto view = std::make_unique<hss::app::AppView>();
    view->Build(renderer, &others[k]->Scene(), others[k]->Device().MaxForce());
    hss::app::PlaceFigure7Panel(renderer, static_cast<int>(k + 1));
    this->Others.push_back(others[k]);
    this->OtherViews.push_back(std::move(view));
  }
  this->setWindowTitle("HSS training: figure 7, the three deformation responses");
}

void qHSSMainWindow::start()
{
  this->Session->Device().SetVirtualPosition(std::array<double, 3>{ 0, 0, 0 }.data());
  for (hss::app::TrainingSession* other : this->Others)
  {
    other->Device().SetVirtualPosition(std::array<double, 3>{ 0, 0, 0 }.data());
    other->Start();
  }
  this->Session->Start(); // the haptic loop and the physics on their threads
  this->Clock.start();
  this->Timer->start(16); // the display rate: 60 Hz where the renderer allows
}

void qHSSMainWindow::quitAfter(int frames, const std::string& screenshot)
{
  this->QuitAfterFrames = frames;
  this->QuitScreenshot = screenshot;
}

void qHSSMainWindow::toolMoved(const double center[3])
{
  double d[3];
  this->Session->WorldToDevice(center, d);
  this->Session->Device().SetVirtualPosition(d);
  for (hss::app::TrainingSession* other : this->Others)
    other->Device().SetVirtualPosition(d); // the same scene: the same device frame
}

void qHSSMainWindow::step()
{
  // The virtual device follows the handle (the haptic loop reads the pose at
  // its next tick, the physics at its next step).
  if (this->Session->Device().IsVirtual())
  {
    this->toolMoved(this->ToolRep->GetCenter());
  }
  const double t = 1e-3 * static_cast<double>(this->Clock.elapsed());
  const double dt = std::max(1e-3, t - this->LastT);
  this->Session->Device().Poll(hss::app::DeviceSession::Now());
  this->Session->Frame(t);
  this->RateHz = this->RateHz > 0 ? 0.9 * this->RateHz + 0.1 / dt : 1.0 / dt;
  this->LastT = t;

  const hss::haptic::LoopState ls = this->Session->Device().Latest();
  if (this->Recorder.IsOpen())
  {
    hss::app::SessionScript::Row r;
    r.T = t;
    std::copy(ls.Pose.Position, ls.Pose.Position + 3, r.V);
    std::copy(ls.Pose.Orientation, ls.Pose.Orientation + 4, r.V + 3);
    r.Jaw = this->JawClosed ? 1 : 0;
    r.Instrument = this->Session->GuiInstrument();
    this->Recorder.Write(r);
  }
  // What the device was sent (after the filter and the safety envelope).
  this->Plot->addSample(t, ls.ModelForce, ls.DeviceForce);
  this->View.Update(ls.DeviceForce);
  for (size_t k = 0; k < this->Others.size(); ++k)
  {
    this->Others[k]->Frame(t);
    double sent[3];
    this->Others[k]->LatestDeviceForce(sent);
    this->OtherViews[k]->Update(sent);
  }
  this->Window->Render();

  this->Status->setText(QString::fromStdString(this->statusText()));
  const std::string failure = this->Session->PhysicsFailure();
  if (!failure.empty() && !this->FailureShown)
  {
    this->FailureShown = true;
    this->FailureLabel->setText(QString::fromStdString(
      "Physics stopped, force set to zero: " + failure + " Press \"Restart session\" to go on."));
    this->FailureLabel->show();
  }
  const auto& m = this->Session->Metrics().Summary();
  this->MetricsLabel->setText(
    QString::asprintf("time %.1f s, path %.0f mm, errors %d (healthy-tissue force %d, tumour %d)",
      m.Duration, 1000.0 * m.PathLength, m.Errors(), m.HealthyForceErrors, m.TumourEntries));

  if (this->QuitAfterFrames > 0 && ++this->Frames >= this->QuitAfterFrames)
  {
    this->Timer->stop();
    if (!this->QuitScreenshot.empty())
    {
      vtkNew<vtkWindowToImageFilter> grab;
      grab->SetInput(this->Window);
      grab->ReadFrontBufferOff();
      vtkNew<vtkPNGWriter> png;
      png->SetFileName(this->QuitScreenshot.c_str());
      png->SetInputConnection(grab->GetOutputPort());
      png->Write();
      std::printf("hss-app: screenshot %s\n", this->QuitScreenshot.c_str());
    }
    this->Session->Stop();
    const hss::haptic::LoopStatistics hs = this->Session->Device().Statistics();
    const hss::response::PhysicsStatistics ps = this->Session->Physics().Statistics();
    std::printf("hss-app: window ran %d frames, haptic loop %llu ticks, physics %llu steps, "
                "contacts %d, %s\n",
      this->Frames, static_cast<unsigned long long>(hs.Ticks),
      static_cast<unsigned long long>(ps.Steps), this->Session->Scene().GetNumberOfContacts(),
      this->Session->Scene().BackendDescription().c_str());
    for (size_t k = 0; k < this->Others.size(); ++k)
    {
      this->Others[k]->Stop();
      std::printf("hss-app: panel %s: physics %llu steps, contacts %d, %s\n",
        hss::app::Figure7Title(static_cast<int>(k + 1)),
        static_cast<unsigned long long>(this->Others[k]->Physics().Statistics().Steps),
        this->Others[k]->Scene().GetNumberOfContacts(),
        this->Others[k]->Scene().BackendDescription().c_str());
    }
    std::printf("hss-app: status line: %s\n", this->statusText().c_str());
    std::fflush(stdout);
    QApplication::quit();
  }
}

std::string qHSSMainWindow::statusText() const
{
  const hss::haptic::LoopStatistics st = this->Session->Device().Statistics();
  const hss::response::PhysicsStatistics ps = this->Session->Physics().Statistics();
  const auto& scene = this->Session->Scene();
  std::string physics;
  if (ps.State == hss::response::PhysicsState::Failed)
  {
    physics = "physics STOPPED";
  }
  else if (ps.Lowered)
  {
    physics = QString::asprintf("physics %.0f Hz (LOWERED from %.0f Hz, steps %.2f ms)", ps.RateHz,
      ps.SetRateHz, ps.StepMeanMs)
                .toStdString();
  }
  else
  {
    physics = QString::asprintf(
      "physics %.0f Hz (step p50 %.2f ms, p99 %.2f ms)", ps.RateHz, ps.StepP50Ms, ps.StepP99Ms)
                .toStdString();
  }
  std::string haptic;
  const std::string lost = this->Session->Device().LinkError();
  if (!lost.empty())
  {
    haptic = lost;
  }
  else if (this->Session->Device().HasHaptics())
  {
    haptic = QString::asprintf("haptic %.0f Hz, period p99 %.0f us, contact model age p99 %.1f ms",
      st.RateHz, st.PeriodP99Us, 1e-3 * st.ModelAgeP99Us)
               .toStdString();
  }
  else
  {
    haptic = "no haptics";
  }
  return physics + " | " + haptic +
    QString::asprintf(" | render %.0f Hz | contacts %d%s", this->RateHz,
      scene.GetNumberOfContacts(), scene.GetToolInTumour() ? " | TOOL IN TUMOUR" : "")
      .toStdString();
}

void qHSSMainWindow::applyOptions()
{
  hss::app::ResponseOptions o = this->Session->Scene().GetOptions();
  o.Deformation = this->Deformation->currentText().toStdString();
  o.Feedback = this->Feedback->currentText().toStdString();
  o.ForceThreshold = this->Threshold->value();
  o.CommonForce = this->CommonForce->value();
  std::string error;
  if (!this->Session->SetOptions(o, error))
  {
    this->statusBar()->showMessage(QString::fromStdString(error), 5000);
    return;
  }
  this->View.SetForceLimit(o.ForceThreshold);
  this->Plot->setLimit(o.ForceThreshold);
}

void qHSSMainWindow::finishSession()
{
  this->Timer->stop();
  // The results: the task's score (docs/training.md) and the metrics.
  const double t = 1e-3 * static_cast<double>(this->Clock.elapsed());
  const hss::score::ExcisionScore score = this->Session->Score(t);
  const bool task = score.Task != "free";
  const std::string text = (task ? hss::app::ExcisionTracker::Text(score) + "\n" : std::string()) +
    this->Session->Metrics().SummaryText();
  QMessageBox box(this);
  box.setWindowTitle("Results");
  box.setText(QString::fromStdString(text));
  QPushButton* save = box.addButton("Export CSV...", QMessageBox::ActionRole);
  QPushButton* json =
    task ? box.addButton("Export score JSON...", QMessageBox::ActionRole) : nullptr;
  box.addButton(QMessageBox::Close);
  box.exec();
  std::string error;
  if (box.clickedButton() == save)
  {
    const QString path = QFileDialog::getSaveFileName(
      this, "Export training metrics", "training-metrics.csv", "CSV (*.csv)");
    if (!path.isEmpty() && !this->Session->Metrics().Export(path.toStdString(), error))
    {
      QMessageBox::warning(this, "Export failed", QString::fromStdString(error));
    }
    if (!path.isEmpty() && task)
    {
      std::ofstream out(path.toStdString() + ".score.csv");
      hss::score::WriteScoreCsv(out, score);
    }
  }
  else if (json && box.clickedButton() == json)
  {
    const QString path =
      QFileDialog::getSaveFileName(this, "Export score", "score.json", "JSON (*.json)");
    if (!path.isEmpty())
    {
      std::ofstream out(path.toStdString());
      hss::score::WriteScoreJson(out, score);
      if (!out)
      {
        QMessageBox::warning(this, "Export failed", "cannot write " + path);
      }
    }
  }
  this->Timer->start(16);
}

bool qHSSMainWindow::record(const std::string& path, std::string& error)
{
  return this->Recorder.Open(path, hss::app::SessionScript::Kind::Device, error);
}

void qHSSMainWindow::openScene(const QString& path)
{
  // The same command line with this scene.
  QStringList args = QCoreApplication::arguments();
  args.removeFirst();
  for (int i = 0; i < args.size(); ++i)
  {
    if (args[i] == "--scene" && i + 1 < args.size())
    {
      args.removeAt(i);
      args.removeAt(i);
      --i;
    }
  }
  args << "--scene" << path;
  this->Timer->stop();
  this->Session->Stop();
  this->Recorder.Close();
  if (!QProcess::startDetached(QCoreApplication::applicationFilePath(), args))
  {
    QMessageBox::warning(this, "Scene", "could not start hss-app on " + path);
    this->Session->Start();
    this->Timer->start(16);
    return;
  }
  QApplication::quit();
}

void qHSSMainWindow::resetSession()
{
  // Tissue (cuts undone), tool, grasp and a failed physics back to the start,
  // and a fresh record.
  this->Session->Restart();
  for (hss::app::TrainingSession* other : this->Others)
    other->Restart();
  this->FailureShown = false;
  this->FailureLabel->hide();
  this->ToolRep->SetCenter(this->Session->Scene().GetToolStart());
  this->Plot->clear();
}
