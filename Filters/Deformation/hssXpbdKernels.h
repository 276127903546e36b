// XPBD constraint projection kernels of TetModel (hssTetModel.h) and the
// schedule they run in.
//
// The packed constraints (32-bit ids, only what the projection reads) are
// stored in schedule order: the constraints whose vertices all lie in part
// 0, then those all in part 1, then the serial rest (constraints across the
// parts, and those topology edits added since the schedule was made). Parts
// 0 and 1 touch disjoint vertex sets and disjoint multipliers, so they are
// projected at the same time on two threads, and the result does not depend
// on whether they are (bit for bit). Within a group the constraints keep
// their packed (spatial) order; the Teschner kernels sweep it as interleaved
// runs so that one projection rarely waits for the previous one's stores; the
// FEM tets of a group are reordered into batches of vertex-disjoint tets
// projected at once (hssXpbdFemBatch.h), the rest swept in plain order
// (Gauss-Seidel stays Gauss-Seidel: the order is fixed, one thread sweeps
// each group in it).
//
// A packed entry taken out by a topology edit becomes a hole (first id -1)
// that the kernels skip; a new or re-wired entry whose vertices leave its
// part goes to the serial end.
#ifndef hssXpbdKernels_h
#define hssXpbdKernels_h

#include "hssFemElement.h"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace hss::deform::xpbd
{
struct Edge
{
  std::int32_t I, J; ///< I < 0: a hole
  double Rest, Compliance, WSum;
};
struct Tet
{
  std::int32_t V[4]; ///< V[0] < 0: a hole
  double InvRest6, Compliance;
};
struct Tri
{
  std::int32_t V[3]; ///< V[0] < 0: a hole
  double InvRest, Compliance;
};
/// An FEM tet: one constraint C = sqrt(2 V Psi) of compliance 1, so that
/// C^2 / 2 is the element energy (hssFemElement.h).
struct FemTet
{
  std::int32_t V[4]; ///< V[0] < 0: a hole
  double Alpha;      ///< neo-Hookean: 1 + 3 mu' / (4 lambda')
  fem::Element E;
};
inline Edge EdgeHole()
{
  return Edge{ -1, -1, 0.0, 0.0, 0.0 };
}
inline Tet TetHole()
{
  return Tet{ { -1, -1, -1, -1 }, 0.0, 0.0 };
}
inline FemTet FemTetHole()
{
  return FemTet{ { -1, -1, -1, -1 }, 0.0, fem::Element{} };
}
inline Tri TriHole()
{
  return Tri{ { -1, -1, -1 }, 0.0, 0.0 };
}

/// Parallel parts of a schedule.
constexpr int Parts = 2;
/// Group starts in a packed array: part p is [Start[p], Start[p + 1]), the
/// serial group [Start[Parts], size). All zero: everything serial.
using Groups = std::array<std::size_t, Parts + 1>;
/// The group packed index h belongs to (Parts: serial).
inline int GroupOf(const Groups& g, std::size_t h)
{
  for (int p = 0; p < Parts; ++p)
  {
    if (h < g[p + 1])
    {
      return p;
    }
  }
  return Parts;
}

/// Gauss-Seidel projection of the packed constraints [begin, end). `factors`
/// holds alpha and 1 / (WSum + alpha) per edge (alpha = compliance / h^2).
void ProjectEdges(const Edge* edges, const double* factors, double* lambda, std::size_t begin,
  std::size_t end, glm::dvec3* x, const double* w);
void ProjectTets(const Tet* tets, double invH2, double* lambda, std::size_t begin, std::size_t end,
  glm::dvec3* x, const double* w);
void ProjectTris(const Tri* tris, double invH2, double* lambda, std::size_t begin, std::size_t end,
  glm::dvec3* x, const double* w);
void ProjectFemTets(const FemTet* tets, double invH2, double* lambda, std::size_t begin,
  std::size_t end, glm::dvec3* x, const double* w);

/// A neo-Hookean tet whose bulk parameter is this many times its shear one
/// or more (Poisson's ratio about 0.49 and above) takes the stiff-volume
/// bound in ProjectFemTet.
constexpr double StiffVolumeRatio = 15.0;
inline bool StiffVolume(const fem::Element& e)
{
  return e.Model == MaterialModel::NeoHookean && e.Lambda > StiffVolumeRatio * e.Mu;
}

/// The stiffness of the stiff-volume bound, k = V (mu' + 2 lambda') / hmin^2
/// (an upper bound of the element stiffness at a vertex near rest), for a
/// StiffVolume tet; 0 otherwise.
inline double StiffVolumeStiffness(const fem::Element& e)
{
  return StiffVolume(e) ? e.Volume * (e.Mu + 2 * e.Lambda) * fem::MaxGradient2(e) : 0.0;
}

/// The bound on an FEM projection's step s = dl / C (vertex i moves by
/// w[i] |s| |f_i|, f2[i] = |f_i|^2); the tightest applies, so the moves keep
/// their direction; HUGE_VAL when there is none.
/// - The trust region (maxStep > 0, cut-made tets): the largest move at most
///   maxStep.
/// - The stiff-volume bound (stiffK > 0): one scalar C linearises the stiff
///   volumetric and the soft deviatoric directions alike, so a small volume
///   change beside a larger shear is overshot by about lambda' / mu' and
///   grows step by step; no vertex takes a step w_i |s| k past what the
///   stiffest mode allows.
inline double StepBound(double maxStep, double stiffK, const double w[4], const double f2[4])
{
  double sMax = HUGE_VAL;
  if (maxStep > 0)
  {
    const double m2 = std::max(std::max(w[0] * w[0] * f2[0], w[1] * w[1] * f2[1]),
      std::max(w[2] * w[2] * f2[2], w[3] * w[3] * f2[3]));
    sMax = maxStep / std::sqrt(m2);
  }
  if (stiffK > 0)
  {
    const double wmax = std::max(std::max(w[0], w[1]), std::max(w[2], w[3]));
    sMax = std::min(sMax, 1.0 / (wmax * stiffK));
  }
  return sMax;
}

/// One FEM tet's projection (ProjectFemTets' body; a hole does nothing).
inline void ProjectFemTet(
  const FemTet& t, double invH2, double& lambda, glm::dvec3* x, const double* w)
{
  // C = sqrt(2 V Psi), gradient -f / C, compliance 1: alpha = 1 / h^2.
  if (t.V[0] < 0)
  {
    return;
  }
  const glm::dvec3 xs[4] = { x[t.V[0]], x[t.V[1]], x[t.V[2]], x[t.V[3]] };
  glm::dvec3 f[4];
  const double energy = t.E.Model == MaterialModel::NeoHookean
    ? fem::NeoHookeanForces(t.E, t.Alpha, xs, f)
    : fem::Forces(t.E, xs, f);
  if (!(energy > 1e-300))
  {
    return;
  }
  const double C = std::sqrt(2 * energy);
  const double w0 = w[t.V[0]], w1 = w[t.V[1]], w2 = w[t.V[2]], w3 = w[t.V[3]];
  const double ws[4] = { w0, w1, w2, w3 };
  const double f2[4] = { glm::dot(f[0], f[0]), glm::dot(f[1], f[1]), glm::dot(f[2], f[2]),
    glm::dot(f[3], f[3]) };
  const double denom = (w0 * f2[0] + w1 * f2[1] + w2 * f2[2] + w3 * f2[3]) / (C * C);
  double dl = (-C - invH2 * lambda) / (denom + invH2);
  if (!std::isfinite(dl))
  {
    return;
  }
  const double sMax = StepBound(t.E.MaxStep, StiffVolumeStiffness(t.E), ws, f2);
  if (std::fabs(dl / C) > sMax)
  {
    dl = std::copysign(sMax * C, dl);
  }
  lambda += dl;
  const double s = dl / C;
  x[t.V[0]] -= (w0 * s) * f[0];
  x[t.V[1]] -= (w1 * s) * f[1];
  x[t.V[2]] -= (w2 * s) * f[2];
  x[t.V[3]] -= (w3 * s) * f[3];
}

/// Splits the vertices for the parallel sweep: the plane normal to the
/// longest axis of the eligible vertices' box that halves their weight
/// (weight: the constraints touching a vertex). part[v] is 0 or 1, or -1
/// for vertices not eligible (cutting's reserve points): every constraint
/// on one of those is serial.
void PartitionVertices(const glm::dvec3* x, std::size_t n, const std::vector<double>& weight,
  const std::vector<std::uint8_t>& eligible, std::vector<std::int8_t>& part);

/// The schedule of `count` constraints of `k` vertex ids each (ids, k per
/// constraint): order[i] is the constraint placed at i; groups as above.
void Schedule(const std::vector<std::int32_t>& ids, int k, const std::vector<std::int8_t>& part,
  std::vector<std::int32_t>& order, Groups& groups);
} // namespace hss::deform::xpbd

#endif
