// The instrument's shadow on the tissue, a depth cue: a shadow-map pass
// (vtkShadowMapBakerPass + vtkShadowMapPass in place of the renderer's
// opaque step; translucent props and overlays such as the force gauge are
// drawn as before) and the light that casts the shadows, a positional spot
// of its own. The view's other lights (the scope's headlight) stay: the
// shadow darkens the spot's share of the light only.
//
// The scope's view has the spot always (a second light fixed to the scope);
// shadows add the pass, so with and without them the lighting differs only
// where the spot's light is blocked. Other views get the spot with the pass.
//
// A light at the camera casts every shadow straight behind what casts it,
// out of sight; the spot therefore sits above the camera (along its view
// up, by a fraction of the distance to what it lights), so the
// instrument's shadow falls on the tissue below the instrument in the image.
#ifndef hssViewShadows_h
#define hssViewShadows_h

#include "vtkLight.h" // the spot (held by a smart pointer)
#include "vtkSmartPointer.h"

class vtkCamera;

class vtkRenderer;

namespace hss::app
{
class ViewShadows
{
public:
  /// Adds the spot to `renderer` (once): it lights whether or not shadows are on.
  void AddLight(vtkRenderer* renderer);
  /// Installs the passes on `renderer` (once), adding the spot if it is not there yet.
  void Enable(vtkRenderer* renderer);
  bool Enabled() const { return this->Renderer != nullptr; }
  /// Places the spot for `camera` aimed at `target` (world, m): at the
  /// camera, raised along its view up by `lift` times the distance to the target.
  void Place(vtkCamera* camera, const double target[3], double lift = 0.4);
  vtkLight* GetLight() const { return this->Light; }
  /// The spot's position and aim (world, m) as last placed.
  const double* GetLightPosition() const { return this->Position; }

private:
  vtkRenderer* Renderer = nullptr;
  vtkSmartPointer<vtkLight> Light;
  double Position[3] = { 0, 0, 0 };
};
} // namespace hss::app

#endif
