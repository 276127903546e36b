// Validation of the FEM tissue laws against analytic solutions, each case a
// mesh-refinement study solved to static equilibrium by TetModel::SolveStatic:
//
// * Uniaxial: a cube pulled or pushed by a uniform nominal traction P on two
//   opposite faces (its centre vertex fixed), free elsewhere: the state is
//   homogeneous uniaxial stress, and the measured strain eps is compared with
//   Hooke's law P = E eps, the material law of (E, nu) at small strain.
//   Linear tets represent a homogeneous state exactly, so the error does not
//   fall with refinement: it is the law's own nonlinearity at that strain
//   (zero for the corotational law, about 1 % at 1 % strain for neo-Hookean)
//   plus the solver tolerance.
// * Cantilever: a slender square beam clamped at one end, bending under its
//   own weight; the tip deflection against Euler-Bernoulli, q L^4 / (8 E I).
//   Linear tets lock in bending: the error falls as the mesh is refined.
//
// Plain C++; cost_ms is the wall time of the static solve (for the bench).
#ifndef hssFemValidation_h
#define hssFemValidation_h

#include "hssFemElement.h"

#include <cstdint>
#include <string>
#include <vector>

namespace hss::deform::validation
{
/// A box of nx x ny x nz cubes of edge h from the origin, 6 tets per cube
/// (Kuhn subdivision along each cube's main diagonal).
void Box(
  int nx, int ny, int nz, double h, std::vector<double>& points, std::vector<std::int64_t>& tets);

struct MeshResult
{
  int Resolution = 0; ///< cubes across the smallest dimension
  std::int64_t Tets = 0;
  double CostMs = 0;   ///< static solve, wall clock
  double Measured = 0; ///< strain (uniaxial) or tip deflection (m, cantilever)
  double Expected = 0; ///< the analytic value of the same quantity
  double ErrorRel = 0; ///< |Measured - Expected| / |Expected|
  int NewtonIterations = 0;
  int LinearIterations = 0;
  bool Converged = false;
};

struct CaseResult
{
  std::string Case; ///< "compression", "extension", "cantilever"
  std::string Law;  ///< the formula in words
  MaterialModel Model = MaterialModel::Corotational;
  double YoungsModulus = 0, PoissonRatio = 0;
  double ToleranceRel = 0;        ///< pass: ErrorRel of the finest mesh below this
  std::vector<MeshResult> Meshes; ///< coarse to fine
  bool Pass = false;
};

/// Uniaxial nominal stress P = E * strain (strain > 0: extension, < 0:
/// compression) on cubes of 1 cm with `resolutions` cubes (even) per edge.
CaseResult Uniaxial(MaterialModel model, double youngsModulus, double poissonRatio, double strain,
  const std::vector<int>& resolutions);

/// A beam L = 10 h, h = 1 cm, density 1000 kg/m^3 under g = 9.81 m/s^2,
/// `resolutions` cubes across its thickness (10x along it).
CaseResult Cantilever(MaterialModel model, double youngsModulus, double poissonRatio,
  const std::vector<int>& resolutions);
} // namespace hss::deform::validation

#endif
