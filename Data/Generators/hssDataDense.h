// The dense collision scenes: many tets of two objects overlapping at once
// (two rotated cubes), a pile of organ copies and an organ's self-collision.
//
//   hss::data::AddDenseScenes(catalog, clinical);   // recipes and scene lists
//   auto cube = hss::data::MakeDenseCube(settings); // kind "dense_cube"
//   auto copy = hss::data::MakeRigidCopy(source, settings); // kind "rigid_copy"
//
// Scenes (manifest names): cubes16 and cubes24, a cube of side 0.1 m of n^3
// cells of 6 tets each and a copy rotated 27 degrees about the axis (1, 2, 3)
// about its centre and moved by (0.05, 0.013, 0.007) m; pile, 12 copies of
// the kidney rotated and stacked so that neighbours overlap; liver_self, the
// liver alone (scenes named *_self are self-collision scenes). The group
// "dense" of `hss bench collision --scenes` is DenseSceneNames.
#ifndef hssDataDense_h
#define hssDataDense_h

#include "hssDataCatalog.h"

#include "vtkSmartPointer.h"

#include <vtk_jsoncpp.h>

class vtkUnstructuredGrid;

namespace hss::data
{
namespace kind
{
constexpr const char* DenseCube = "dense_cube"; ///< a tet cube, optionally rotated and moved
constexpr const char* RigidCopy = "rigid_copy"; ///< a rotated, moved copy of another mesh
}

/// The dense scenes, comma separated.
constexpr const char* DenseSceneNames = "cubes16,cubes24,pile,liver_self";

/// Appends the dense scenes' recipes (the organ ones only when clinical).
void AddDenseScenes(Catalog& c, bool clinical);

/// Settings: cells (n), size_m, axis [3], angle_deg, translation_m [3]. The
/// cube's minimum corner is at the origin before it is rotated about its
/// centre and moved. nullptr for invalid settings.
vtkSmartPointer<vtkUnstructuredGrid> MakeDenseCube(const Json::Value& s);

/// Settings: axis [3], angle_deg, translation_m [3]: the source's points are
/// rotated about their centroid, then moved; same cells. nullptr for an
/// invalid axis.
vtkSmartPointer<vtkUnstructuredGrid> MakeRigidCopy(
  vtkUnstructuredGrid* source, const Json::Value& s);
}

#endif
