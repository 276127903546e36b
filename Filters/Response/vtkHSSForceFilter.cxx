#include "vtkHSSForceFilter.h"

#include "hssForceMap.h"

#include "vtkObjectFactory.h"

struct vtkHSSForceFilter::Internals
{
  hss::response::ForceSmoother Smoother;
};

vtkStandardNewMacro(vtkHSSForceFilter);

vtkHSSForceFilter::vtkHSSForceFilter()
  : Internal(new Internals)
{
}

vtkHSSForceFilter::~vtkHSSForceFilter() = default;

bool vtkHSSForceFilter::SetMapping(const char* name)
{
  hss::response::ForceMapping m;
  if (!name || !hss::response::ParseForceMapping(name, m))
  {
    vtkErrorMacro(
      "unknown force mapping '" << (name ? name : "(null)") << "': use A1, A2, A3 or A3Norm");
    return false;
  }
  this->SetMapping(static_cast<int>(m));
  return true;
}

const char* vtkHSSForceFilter::GetMappingAsString()
{
  return hss::response::ForceMappingName(static_cast<hss::response::ForceMapping>(this->Mapping));
}

bool vtkHSSForceFilter::Map(const double force[3], double mapped[3])
{
  hss::response::ForceMapSettings s;
  s.ForceThreshold = this->ForceThreshold;
  s.CommonForce = this->CommonForce;
  s.Mapping = static_cast<hss::response::ForceMapping>(this->Mapping);
  const auto status = hss::response::MapForce(s, force, mapped);
  if (status != hss::response::MapStatus::Ok)
  {
    vtkErrorMacro(<< hss::response::MapStatusMessage(status));
    return false;
  }
  return true;
}

double vtkHSSForceFilter::GetSmallSignalGain()
{
  hss::response::ForceMapSettings s;
  s.ForceThreshold = this->ForceThreshold;
  s.CommonForce = this->CommonForce;
  s.Mapping = static_cast<hss::response::ForceMapping>(this->Mapping);
  return hss::response::SmallSignalGain(s);
}

void vtkHSSForceFilter::PushSample(double t, const double force[3])
{
  this->Internal->Smoother.Push(t, force);
}

void vtkHSSForceFilter::Sample(double t, double out[3])
{
  this->Internal->Smoother.Sample(t, out);
}

void vtkHSSForceFilter::ResetSmoothing()
{
  this->Internal->Smoother.Reset();
}

void vtkHSSForceFilter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "ForceThreshold: " << this->ForceThreshold << "\n";
  os << indent << "CommonForce: " << this->CommonForce << "\n";
  os << indent << "Mapping: " << this->GetMappingAsString() << "\n";
  os << indent << "SmallSignalGain: " << this->GetSmallSignalGain() << "\n";
}
