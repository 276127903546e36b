// The project's meshes and scenes: one recipe per mesh (its generator kind and
// every setting that determines it) and the scene lists of the manifest.
//
// The settings below were tuned so that the meshes land on the sizes of the
// paper (see hssDataCatalog.cxx for the numbers they give).
#ifndef hssDataCatalog_h
#define hssDataCatalog_h

#include <vtk_jsoncpp.h>

#include <map>
#include <string>
#include <vector>

namespace hss::data
{
/// Kinds of generators a recipe can name.
namespace kind
{
constexpr const char* LayoutBlock = "layout_block"; ///< one block of a block layout
constexpr const char* Organ = "organ";              ///< label image -> surface -> TetGen
constexpr const char* Ellipsoid = "ellipsoid";      ///< TetGen on a triangulated ellipsoid
}

struct MeshRecipe
{
  std::string Name;
  std::string Kind;
  Json::Value Settings;            ///< all generator settings (hashed for the cache)
  std::vector<std::string> Inputs; ///< meshes this one is placed against (made first)
  /// Expected size: exact (tolerance 0) or relative tolerance, checked after
  /// generation (a mesh off its target is an error).
  long long TargetPoints = 0;
  long long TargetTets = 0;
  double Tolerance = 0.0;
};

struct Catalog
{
  std::vector<MeshRecipe> Meshes; ///< in generation order (inputs first)
  std::map<std::string, std::vector<std::string>> Scenes;
};

/// Everything `hss data` makes; without the clinical part (no label image)
/// the organ meshes, scene A and the meshes placed against the kidney are left out.
Catalog DefaultCatalog(bool clinical = true);
}

#endif
