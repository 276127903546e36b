// Tetrahedral mesh quality, plain C++ (no VTK pipeline).
//
// Usage:
//   hss::meshing::TetQuality q = hss::meshing::ComputeTetQuality(
//     points, numberOfPoints, tets, numberOfTets);  // xyz triples, 4 ids a tet
//   q.MinDihedralDeg, q.MaxDihedralDeg, q.Inverted, q.Degenerate
//
// Orientation follows VTK's VTK_TETRA convention: a tet (p0, p1, p2, p3) is
// positive when (p1 - p0) x (p2 - p0) . (p3 - p0) > 0. A tet is degenerate
// when |6V| <= 1e-12 * L^3 (L its longest edge); degenerate tets are not
// counted as inverted. Dihedral angles are taken over the non-degenerate tets.
#ifndef hssMeshQuality_h
#define hssMeshQuality_h

#include "hssFiltersMeshingModule.h" // export macro

#include <cstdint>

// Not for the wrappers (their parser predates C++17 nested namespaces).
#ifndef __VTK_WRAP__
namespace hss::meshing
{
struct TetQuality
{
  std::int64_t NumberOfTets = 0;
  double MinDihedralDeg = 0.0; ///< smallest dihedral angle, degrees (0 if no valid tet)
  double MaxDihedralDeg = 0.0; ///< largest dihedral angle, degrees
  std::int64_t Inverted = 0;   ///< tets with negative signed volume
  std::int64_t Degenerate = 0; ///< tets with |6V| <= 1e-12 L^3
  std::int64_t BadIds = 0;     ///< tets naming a point id outside [0, numberOfPoints)
  double MinVolume = 0.0;      ///< smallest signed volume
  double TotalVolume = 0.0;    ///< sum of signed volumes
};

/// Signed volume of the tet (a, b, c, d): ((b-a) x (c-a)) . (d-a) / 6.
HSSFILTERSMESHING_EXPORT double SignedTetVolume(
  const double a[3], const double b[3], const double c[3], const double d[3]);

/// True when |6V| <= 1e-12 L^3 (L the longest edge): a zero-volume tet.
HSSFILTERSMESHING_EXPORT bool IsDegenerateTet(
  const double a[3], const double b[3], const double c[3], const double d[3]);

/// The six dihedral angles (degrees) of the tet (a, b, c, d), at the edges
/// ab, ac, ad, bc, bd, cd. Returns false for a degenerate tet.
HSSFILTERSMESHING_EXPORT bool TetDihedralAngles(
  const double a[3], const double b[3], const double c[3], const double d[3], double angles[6]);

/// Quality of a whole mesh: points are 3 * numberOfPoints coordinates, tets
/// are 4 * numberOfTets point ids.
HSSFILTERSMESHING_EXPORT TetQuality ComputeTetQuality(const double* points,
  std::int64_t numberOfPoints, const std::int64_t* tets, std::int64_t numberOfTets);
}
#endif // __VTK_WRAP__

#endif
