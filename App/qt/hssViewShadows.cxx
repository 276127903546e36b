#include "hssViewShadows.h"

#include "vtkCamera.h"
#include "vtkLight.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkRenderPassCollection.h"
#include "vtkRenderStepsPass.h"
#include "vtkRenderer.h"
#include "vtkSequencePass.h"
#include "vtkShadowMapBakerPass.h"
#include "vtkShadowMapPass.h"

#include <cmath>

namespace hss::app
{
void ViewShadows::Enable(vtkRenderer* renderer)
{
  if (this->Renderer || !renderer)
  {
    return;
  }
  this->Renderer = renderer;
  // The renderer's usual steps (camera, lights, opaque, translucent,
  // volumes, overlay) with the opaque step replaced by: bake the shadow
  // maps of the lights that cast shadows, then draw the opaque props
  // receiving them.
  vtkNew<vtkShadowMapPass> shadows;
  vtkNew<vtkRenderPassCollection> opaque;
  opaque->AddItem(shadows->GetShadowMapBakerPass());
  opaque->AddItem(shadows);
  vtkNew<vtkSequencePass> sequence;
  sequence->SetPasses(opaque);
  vtkNew<vtkRenderStepsPass> steps;
  steps->SetOpaquePass(sequence);
  renderer->SetPass(steps);
  this->AddLight(renderer);
}

void ViewShadows::AddLight(vtkRenderer* renderer)
{
  if (this->Light || !renderer)
  {
    return;
  }
  // A positional scene light with a cone below 90 degrees casts shadows
  // (vtkShadowMapBakerPass::LightCreatesShadow); a headlight does not.
  this->Light = vtkSmartPointer<vtkLight>::New();
  this->Light->SetLightTypeToSceneLight();
  this->Light->SetPositional(true);
  this->Light->SetConeAngle(80);
  this->Light->SetAttenuationValues(1, 0, 0);
  this->Light->SetIntensity(0.7);
  renderer->AddLight(this->Light);
}

void ViewShadows::Place(vtkCamera* camera, const double target[3], double lift)
{
  if (!this->Light || !camera)
  {
    return;
  }
  double eye[3], up[3];
  camera->GetPosition(eye);
  camera->GetViewUp(up);
  vtkMath::Normalize(up);
  const double distance = std::sqrt(vtkMath::Distance2BetweenPoints(eye, target));
  for (int k = 0; k < 3; ++k)
  {
    this->Position[k] = eye[k] + lift * distance * up[k];
  }
  this->Light->SetPosition(this->Position);
  this->Light->SetFocalPoint(target);
}
} // namespace hss::app
