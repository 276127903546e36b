# HSS::Widgets: interaction and display helpers of the training app.
set(classes
  vtkHSSContactHighlight
  vtkHSSForceGaugeRepresentation
  vtkHSSToolRepresentation
  vtkHSSToolWidget)

vtk_module_add_module(HSS::Widgets
  CLASSES ${classes})
