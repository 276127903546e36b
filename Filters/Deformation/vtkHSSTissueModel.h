/**
 * @class   vtkHSSTissueModel
 * @brief   Runs the soft-tissue model (hssTetModel.h) on a tetrahedral grid.
 *
 * Input: a vtkUnstructuredGrid of tetrahedra (rest shape, SI units) with an
 * optional uint8 point array "Fixed" (non-zero = fixed vertex) and an
 * optional 3-component point array "ExternalForce" (N). The filter starts
 * from rest and advances NumberOfSteps steps of TimeStep seconds with the
 * chosen integrator ("xpbd", "implicit", "verlet"). Output: the deformed grid
 * with point arrays "Displacement" (m), "Velocity" (m/s), "ElasticForce" (N)
 * and field data "PotentialEnergy", "KineticEnergy" (J) and "StepMs" (mean
 * wall time of one step). Zero-volume tets are skipped and inverted rest tets
 * kept as they are, each with a warning giving their number.
 */
#ifndef vtkHSSTissueModel_h
#define vtkHSSTissueModel_h

#include "hssFiltersDeformationModule.h" // export macro
#include "vtkUnstructuredGridAlgorithm.h"

#include <string> // for std::string

class HSSFILTERSDEFORMATION_EXPORT vtkHSSTissueModel : public vtkUnstructuredGridAlgorithm
{
public:
  static vtkHSSTissueModel* New();
  vtkTypeMacro(vtkHSSTissueModel, vtkUnstructuredGridAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Material (SI): density kg/m^3, stiffnesses Pa, damping 1/s.
  vtkSetMacro(Density, double);
  vtkGetMacro(Density, double);
  vtkSetMacro(DistanceStiffness, double);
  vtkGetMacro(DistanceStiffness, double);
  vtkSetMacro(VolumeStiffness, double);
  vtkGetMacro(VolumeStiffness, double);
  vtkSetMacro(AreaStiffness, double);
  vtkGetMacro(AreaStiffness, double);
  vtkSetMacro(Damping, double);
  vtkGetMacro(Damping, double);
  ///@}

  ///@{
  /// Integrator by name: "xpbd" (default), "implicit", "verlet".
  vtkSetStdStringFromCharMacro(Integrator);
  vtkGetCharFromStdStringMacro(Integrator);
  vtkSetClampMacro(Iterations, int, 1, 10000);
  vtkGetMacro(Iterations, int);
  ///@}

  ///@{
  /// Time step (s) and number of steps.
  vtkSetMacro(TimeStep, double);
  vtkGetMacro(TimeStep, double);
  vtkSetClampMacro(NumberOfSteps, int, 0, 1000000);
  vtkGetMacro(NumberOfSteps, int);
  ///@}

protected:
  vtkHSSTissueModel() = default;
  ~vtkHSSTissueModel() override = default;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  double Density = 1050.0;
  double DistanceStiffness = 3.0e3;
  double VolumeStiffness = 3.0e4;
  double AreaStiffness = 1.0e3;
  double Damping = 5.0;
  std::string Integrator = "xpbd";
  int Iterations = 10;
  double TimeStep = 0.001;
  int NumberOfSteps = 1;

private:
  vtkHSSTissueModel(const vtkHSSTissueModel&) = delete;
  void operator=(const vtkHSSTissueModel&) = delete;
};

#endif
