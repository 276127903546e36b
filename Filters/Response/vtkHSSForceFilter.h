/**
 * @class   vtkHSSForceFilter
 * @brief   Maps the simulation's feedback force into the haptic device's range.
 *
 * A thin vtkObject around hss::response::MapForce (hssForceMap.h): the force
 * threshold (the device limit, N), the common force (a typical raw force
 * magnitude, N) and the mapping A1, A2, A3 or A3Norm (default). Map() never
 * returns NaN/inf; a NaN input gives zero and reports an error. It also holds
 * the smoothing step (linear interpolation between successive simulation
 * outputs sampled at the haptic rate): PushSample() / Sample().
 */
#ifndef vtkHSSForceFilter_h
#define vtkHSSForceFilter_h

#include "hssFiltersResponseModule.h" // export macro
#include "vtkObject.h"

#include <memory> // for std::unique_ptr

class HSSFILTERSRESPONSE_EXPORT vtkHSSForceFilter : public vtkObject
{
public:
  static vtkHSSForceFilter* New();
  vtkTypeMacro(vtkHSSForceFilter, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Mappings
  {
    A1 = 0,
    A2 = 1,
    A3 = 2,
    A3Norm = 3
  };

  ///@{
  /// Device force limit in N (default 2, the clinical setting). Must be > 0.
  vtkSetMacro(ForceThreshold, double);
  vtkGetMacro(ForceThreshold, double);
  ///@}

  ///@{
  /// Typical raw force magnitude in N (default 5). Must be > 0.
  vtkSetMacro(CommonForce, double);
  vtkGetMacro(CommonForce, double);
  ///@}

  ///@{
  /// The mapping, by enum or by name ("A1", "A2", "A3", "A3Norm").
  vtkSetClampMacro(Mapping, int, A1, A3Norm);
  vtkGetMacro(Mapping, int);
  /// Returns false (and reports an error) for an unknown name.
  bool SetMapping(const char* name);
  const char* GetMappingAsString();
  ///@}

  /// Maps one force. Returns false (and reports an error) for NaN input or
  /// bad settings, with `mapped` set to zero.
  bool Map(const double force[3], double mapped[3]);

  /// d mapped / d force at zero force (T / (2 c) for A3 and A3Norm).
  double GetSmallSignalGain();

  ///@{
  /// Smoothing: a new simulation output at time t (s), and the interpolated
  /// force at haptic time t (one simulation period of delay, see hssForceMap.h).
  void PushSample(double t, const double force[3]);
  void Sample(double t, double out[3]);
  void ResetSmoothing();
  ///@}

protected:
  vtkHSSForceFilter();
  ~vtkHSSForceFilter() override;

  double ForceThreshold = 2.0;
  double CommonForce = 5.0;
  int Mapping = A3Norm;

private:
  vtkHSSForceFilter(const vtkHSSForceFilter&) = delete;
  void operator=(const vtkHSSForceFilter&) = delete;
  struct Internals;
  std::unique_ptr<Internals> Internal;
};

#endif
