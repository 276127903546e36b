// Helpers shared by the HSS::FiltersMeshing tests.
#ifndef hssMeshingTestUtil_h
#define hssMeshingTestUtil_h

#include "vtkAlgorithm.h"
#include "vtkCommand.h"
#include "vtkExecutive.h"
#include "vtkNew.h"
#include "vtkTestErrorObserver.h"

#include <string>

namespace hss::meshing::test
{
/// Observes errors of a filter and of its executive (both report a failed run).
struct Errors
{
  vtkNew<vtkTest::ErrorObserver> Filter;
  vtkNew<vtkTest::ErrorObserver> Executive;
  explicit Errors(vtkAlgorithm* a)
  {
    a->AddObserver(vtkCommand::ErrorEvent, this->Filter);
    a->AddObserver(vtkCommand::WarningEvent, this->Filter);
    a->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, this->Executive);
  }
  bool Any() const { return this->Filter->GetError() || this->Executive->GetError(); }
  std::string Message() const { return this->Filter->GetErrorMessage(); }
  void Clear()
  {
    this->Filter->Clear();
    this->Executive->Clear();
  }
};
}

#endif
