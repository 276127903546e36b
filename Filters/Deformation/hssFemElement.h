// Hyperelastic linear tetrahedra set by Young's modulus E and Poisson's ratio
// nu: the energy of one element, its nodal forces (minus the gradient) and
// its stiffness applied to a displacement, for two laws of the deformation
// gradient F = Ds Dm^-1 (Ds, Dm: the deformed and rest edge matrices):
//
// * corotational linear elasticity: Psi = mu |F - R|^2 + lambda/2 (tr(R^T F) - 3)^2
//   with R the rotation of F (polar decomposition: Higham's Newton iteration
//   for det F > 0, else through the SVD with the sign of the smallest
//   singular value flipped for inverted elements). Its
//   first Piola-Kirchhoff stress P = 2 mu (F - R) + lambda (tr(R^T F) - 3) R is
//   exact; the stiffness is the warped linear one (dP = R (2 mu sym(R^T dF) +
//   lambda tr(R^T dF) I), exact at rest, R's change ignored), positive
//   semi-definite, so a Newton solve with it converges (linearly where R
//   changes) to the exact equilibrium.
// * stable neo-Hookean (Smith, de Goes and Kim 2018, the form with the
//   log(I_C + 1) term): Psi = mu'/2 (I_C - 3) + lambda'/2 (J - alpha)^2 -
//   mu'/2 log(I_C + 1) (less its value at rest, so that rest has zero energy), I_C = |F|^2, J = det
//   F, alpha = 1 + 3 mu' / (4 lambda'), with mu' = 4/3 mu and lambda' = lambda + 5/6 mu so that it
//   linearises to the Lame parameters mu, lambda of (E, nu). Rest-stable and defined for inverted
//   elements; the stiffness is its exact Hessian near rest and, where its
//   indefinite term lambda' (J - alpha) dCof(F) outgrows the shear term
//   (strong compression, inversion), the Hessian without it (positive
//   semi-definite; CG also stops at negative curvature).
//
// Plain C++ with GLM, no state: the element record holds the rest data.
#ifndef hssFemElement_h
#define hssFemElement_h

#include "hssFemLog.h"

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <string>

namespace hss::deform
{
/// The elastic law of a body.
enum class MaterialModel : int
{
  Teschner = 0,     ///< distance, volume and area energies (hssTetModel.h)
  Corotational = 1, ///< corotational linear FEM
  NeoHookean = 2    ///< stable neo-Hookean FEM (Smith, de Goes, Kim 2018)
};
const char* MaterialModelName(MaterialModel m);
/// Parses "teschner", "corotational" / "corotated", "neohookean" / "neo-hookean" /
/// "stable-neohookean".
bool ParseMaterialModel(const std::string& name, MaterialModel& m);

namespace fem
{
/// Lame parameters of (E, nu): mu = E / (2 (1 + nu)), lambda = E nu / ((1 + nu)(1 - 2 nu)).
/// False (and nothing set) unless E > 0 is finite and -1 < nu < 0.5.
bool LameParameters(double youngsModulus, double poissonRatio, double& mu, double& lambda);

/// The rest data of one linear tet (stored per element by TetModel).
struct Element
{
  glm::dmat3 DmInv{ 1.0 }; ///< inverse rest edge matrix [X1-X0, X2-X0, X3-X0]^-1
  double Volume = 0;       ///< rest volume |det Dm| / 6 (m^3)
  double Mu = 0;           ///< the law's own shear parameter (mu' for neo-Hookean), Pa
  double Lambda = 0;       ///< the law's own bulk parameter (lambda'), Pa
  MaterialModel Model = MaterialModel::Corotational;
  /// XPBD's trust region: when > 0, one projection of the element moves no
  /// vertex by more than this (m). Set on the tets a topology edit made,
  /// which can be slivers (TetModel::EditBody); 0 (none) otherwise.
  float MaxStep = 0;
};

/// Rest data from the rest positions; false when the tet is flat (|det Dm| <= 0).
bool MakeElement(const glm::dvec3 x[4], Element& e);
/// Sets Mu and Lambda of `e` for `model` from (E, nu); false on invalid (E, nu)
/// or a model that is not an FEM one.
bool SetMaterial(Element& e, MaterialModel model, double youngsModulus, double poissonRatio);

/// The largest squared norm of the barycentric gradients (the rows of DmInv
/// and minus their sum), 1 / m^2: 1 / the smallest height squared.
double MaxGradient2(const Element& e);
/// The rest shape's smallest height (m): 1 / sqrt(MaxGradient2).
double SmallestHeight(const Element& e);
/// Deformation gradient of the element at x.
glm::dmat3 DeformationGradient(const Element& e, const glm::dvec3 x[4]);
/// Rotation of F (det +1), closest to F for det F > 0.
glm::dmat3 Rotation(const glm::dmat3& F);
/// Energy density Psi(F) (J / m^3) and first Piola-Kirchhoff stress P (Pa).
double EnergyDensity(const Element& e, const glm::dmat3& F);
glm::dmat3 Stress(const Element& e, const glm::dmat3& F);

/// Elastic energy V Psi (J).
double Energy(const Element& e, const glm::dvec3 x[4]);
/// Nodal elastic forces f = -d(V Psi)/dx (N); returns V Psi.
double Forces(const Element& e, const glm::dvec3 x[4], glm::dvec3 f[4]);
/// Forces() of a neo-Hookean element given its alpha = 1 + 3 mu' / (4 lambda'),
/// inline for the XPBD sweep; Forces() calls it, so both give the same bits.
inline double NeoHookeanForces(
  const Element& e, double alpha, const glm::dvec3 x[4], glm::dvec3 f[4]);

/// What the stiffness at one configuration needs (computed once per solve step).
struct Linearization
{
  glm::dmat3 F{ 1.0 };
  glm::dmat3 R{ 1.0 };   ///< corotational: the rotation of F
  glm::dmat3 Cof{ 1.0 }; ///< neo-Hookean: dJ/dF
  double J = 1, IC = 3;
  /// Neo-Hookean: the indefinite term of the Hessian is left out here (see
  /// Linearize), so the stiffness is positive semi-definite, not exact.
  bool Filtered = false;
};
Linearization Linearize(const Element& e, const glm::dvec3 x[4]);
/// Stress differential dP for a change dF of F at the linearisation point.
glm::dmat3 StressDifferential(const Element& e, const Linearization& l, const glm::dmat3& dF);
/// Adds K p to out[0..3] (K: the element stiffness at `l`, p: nodal displacements).
void AddStiffnessProduct(
  const Element& e, const Linearization& l, const glm::dvec3 p[4], glm::dvec3 out[4]);
/// Scalar estimate of each node's diagonal stiffness block (its trace / 3), N/m.
double DiagonalEstimate(const Element& e, int node);
inline double NeoHookeanForces(
  const Element& e, double alpha, const glm::dvec3 x[4], glm::dvec3 f[4])
{
  // Stress() and EnergyDensity() in one pass: I_C and J computed once, the
  // same expressions as those two.
  const glm::dmat3 F = glm::dmat3(x[1] - x[0], x[2] - x[0], x[3] - x[0]) * e.DmInv;
  const double ic = glm::dot(F[0], F[0]) + glm::dot(F[1], F[1]) + glm::dot(F[2], F[2]);
  const double J = glm::determinant(F);
  const glm::dmat3 cof(glm::cross(F[1], F[2]), glm::cross(F[2], F[0]), glm::cross(F[0], F[1]));
  const glm::dmat3 P = e.Mu * (1 - 1 / (ic + 1)) * F + e.Lambda * (J - alpha) * cof;
  const glm::dmat3 H = -e.Volume * P * glm::transpose(e.DmInv);
  f[1] = H[0];
  f[2] = H[1];
  f[3] = H[2];
  f[0] = -(H[0] + H[1] + H[2]);
  return e.Volume *
    (0.5 * e.Mu * (ic - 3) +
      0.5 * e.Lambda * ((J - alpha) * (J - alpha) - (1 - alpha) * (1 - alpha)) -
      0.5 * e.Mu * Log((ic + 1) / 4));
}
} // namespace fem
} // namespace hss::deform

#endif
