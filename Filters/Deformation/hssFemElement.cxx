#include "hssFemElement.h"

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>

namespace hss::deform
{
using glm::dmat3;
using glm::dvec3;

const char* MaterialModelName(MaterialModel m)
{
  switch (m)
  {
    case MaterialModel::Teschner:
      return "teschner";
    case MaterialModel::Corotational:
      return "corotational";
    case MaterialModel::NeoHookean:
      return "neohookean";
  }
  return "unknown";
}

bool ParseMaterialModel(const std::string& name, MaterialModel& m)
{
  std::string s;
  for (char c : name)
  {
    s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  if (s == "teschner")
  {
    m = MaterialModel::Teschner;
  }
  else if (s == "corotational" || s == "corotated")
  {
    m = MaterialModel::Corotational;
  }
  else if (s == "neohookean" || s == "neo-hookean" || s == "stable-neohookean")
  {
    m = MaterialModel::NeoHookean;
  }
  else
  {
    return false;
  }
  return true;
}

namespace fem
{
namespace
{
double Frobenius(const dmat3& a, const dmat3& b)
{
  return glm::dot(a[0], b[0]) + glm::dot(a[1], b[1]) + glm::dot(a[2], b[2]);
}

dmat3 EdgeMatrix(const dvec3 x[4])
{
  return dmat3(x[1] - x[0], x[2] - x[0], x[3] - x[0]);
}

/// dJ/dF: the columns f1 x f2, f2 x f0, f0 x f1.
dmat3 Cofactor(const dmat3& F)
{
  return dmat3(glm::cross(F[1], F[2]), glm::cross(F[2], F[0]), glm::cross(F[0], F[1]));
}

/// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations:
/// a = V diag(w) V^T, V's columns the eigenvectors.
void SymmetricEigen(dmat3 a, dvec3& w, dmat3& v)
{
  v = dmat3(1.0);
  for (int sweep = 0; sweep < 30; ++sweep)
  {
    const double off = a[1][0] * a[1][0] + a[2][0] * a[2][0] + a[2][1] * a[2][1];
    const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (!(off > 1e-32 * diag))
    {
      break;
    }
    for (int p = 0; p < 2; ++p)
    {
      for (int q = p + 1; q < 3; ++q)
      {
        const double apq = a[q][p];
        if (apq == 0)
        {
          continue;
        }
        const double theta = (a[q][q] - a[p][p]) / (2 * apq);
        const double t =
          (theta >= 0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        dmat3 g(1.0); // rotation in the (p, q) plane
        g[p][p] = c;
        g[q][q] = c;
        g[q][p] = s;
        g[p][q] = -s;
        a = glm::transpose(g) * a * g;
        v = v * g;
      }
    }
  }
  w = dvec3(a[0][0], a[1][1], a[2][2]);
}

/// Any unit vector orthogonal to u.
dvec3 Orthogonal(const dvec3& u)
{
  const dvec3 t = std::fabs(u.x) < 0.6 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
  return glm::normalize(glm::cross(u, t));
}
} // namespace

bool LameParameters(double E, double nu, double& mu, double& lambda)
{
  if (!(E > 0) || !std::isfinite(E) || !(nu > -1.0) || !(nu < 0.5))
  {
    return false;
  }
  mu = E / (2 * (1 + nu));
  lambda = E * nu / ((1 + nu) * (1 - 2 * nu));
  return true;
}

bool MakeElement(const dvec3 x[4], Element& e)
{
  const dmat3 dm = EdgeMatrix(x);
  const double det = glm::determinant(dm);
  if (!(std::fabs(det) > 0) || !std::isfinite(det))
  {
    return false;
  }
  e.DmInv = glm::inverse(dm);
  e.Volume = std::fabs(det) / 6.0;
  return true;
}

bool SetMaterial(Element& e, MaterialModel model, double E, double nu)
{
  double mu, lambda;
  if (model == MaterialModel::Teschner || !LameParameters(E, nu, mu, lambda))
  {
    return false;
  }
  e.Model = model;
  if (model == MaterialModel::NeoHookean)
  {
    e.Mu = 4.0 / 3.0 * mu;
    e.Lambda = lambda + 5.0 / 6.0 * mu;
  }
  else
  {
    e.Mu = mu;
    e.Lambda = lambda;
  }
  return true;
}

double MaxGradient2(const Element& e)
{
  const dmat3& d = e.DmInv;
  dvec3 r[4];
  for (int j = 0; j < 3; ++j)
  {
    r[j] = dvec3(d[0][j], d[1][j], d[2][j]); // row j: vertex j + 1
  }
  r[3] = -(r[0] + r[1] + r[2]);
  double g = 0;
  for (const dvec3& v : r)
  {
    g = std::max(g, glm::dot(v, v));
  }
  return g;
}

double SmallestHeight(const Element& e)
{
  const double g = MaxGradient2(e);
  return g > 0 ? 1 / std::sqrt(g) : 0.0;
}

dmat3 DeformationGradient(const Element& e, const dvec3 x[4])
{
  return EdgeMatrix(x) * e.DmInv;
}

namespace
{
/// The rotation of F for det F > 0: the orthogonal polar factor by Higham's
/// Newton iteration X <- (g X + X^-T / g) / 2, g = sqrt(|X^-1| / |X|)
/// (Frobenius norms), quadratic once near; false when it does not settle
/// within 30 steps (then the SVD decides).
bool PolarRotation(const dmat3& F, dmat3& R)
{
  auto frobenius = [](const dmat3& m)
  { return std::sqrt(glm::dot(m[0], m[0]) + glm::dot(m[1], m[1]) + glm::dot(m[2], m[2])); };
  dmat3 x = F;
  for (int k = 0; k < 30; ++k)
  {
    const double det = glm::determinant(x);
    if (!(det > 0) || !std::isfinite(det))
    {
      return false;
    }
    const dmat3 inv = glm::inverse(x);
    const double g = std::sqrt(frobenius(inv) / frobenius(x));
    const dmat3 next = 0.5 * (g * x + glm::transpose(inv) / g);
    const double change = frobenius(next - x);
    x = next;
    if (change < 1e-9) // |x| is sqrt(3) near the end: one more step reaches rounding
    {
      const dmat3 inv2 = glm::inverse(x);
      R = 0.5 * (x + glm::transpose(inv2));
      return true;
    }
  }
  return false;
}
} // namespace

dmat3 Rotation(const dmat3& F)
{
  dmat3 polar;
  if (glm::determinant(F) > 0 && PolarRotation(F, polar))
  {
    return polar;
  }
  dvec3 w;
  dmat3 v;
  SymmetricEigen(glm::transpose(F) * F, w, v);
  // Descending singular values, V a rotation.
  int order[3] = { 0, 1, 2 };
  std::sort(order, order + 3, [&](int a, int b) { return w[a] > w[b]; });
  dmat3 vs(v[order[0]], v[order[1]], v[order[2]]);
  if (glm::determinant(vs) < 0)
  {
    vs[2] = -vs[2];
  }
  const double scale = std::sqrt(std::max(w[order[0]], 0.0));
  if (!(scale > 0))
  {
    return dmat3(1.0);
  }
  // U's first two columns from F v / sigma, the third their cross product, so
  // that det U = +1 (the smallest singular value takes the sign of det F).
  dvec3 u0 = F * vs[0];
  u0 /= glm::length(u0);
  dvec3 u1 = F * vs[1];
  u1 -= glm::dot(u0, u1) * u0;
  const double l1 = glm::length(u1);
  u1 = l1 > 1e-12 * scale ? u1 / l1 : Orthogonal(u0);
  const dmat3 u(u0, u1, glm::cross(u0, u1));
  return u * glm::transpose(vs);
}

double EnergyDensity(const Element& e, const dmat3& F)
{
  if (e.Model == MaterialModel::NeoHookean)
  {
    const double ic = Frobenius(F, F), J = glm::determinant(F);
    const double alpha = 1 + 0.75 * e.Mu / e.Lambda;
    // minus Psi(I), so that the rest state has zero energy
    return 0.5 * e.Mu * (ic - 3) +
      0.5 * e.Lambda * ((J - alpha) * (J - alpha) - (1 - alpha) * (1 - alpha)) -
      0.5 * e.Mu * Log((ic + 1) / 4);
  }
  const dmat3 R = Rotation(F);
  const dmat3 d = F - R;
  const double tr = Frobenius(R, F) - 3;
  return e.Mu * Frobenius(d, d) + 0.5 * e.Lambda * tr * tr;
}

dmat3 Stress(const Element& e, const dmat3& F)
{
  if (e.Model == MaterialModel::NeoHookean)
  {
    const double ic = Frobenius(F, F), J = glm::determinant(F);
    const double alpha = 1 + 0.75 * e.Mu / e.Lambda;
    return e.Mu * (1 - 1 / (ic + 1)) * F + e.Lambda * (J - alpha) * Cofactor(F);
  }
  const dmat3 R = Rotation(F);
  return 2 * e.Mu * (F - R) + e.Lambda * (Frobenius(R, F) - 3) * R;
}

double Energy(const Element& e, const dvec3 x[4])
{
  return e.Volume * EnergyDensity(e, DeformationGradient(e, x));
}

double Forces(const Element& e, const dvec3 x[4], dvec3 f[4])
{
  if (e.Model == MaterialModel::NeoHookean)
  {
    return NeoHookeanForces(e, 1 + 0.75 * e.Mu / e.Lambda, x, f);
  }
  const dmat3 F = DeformationGradient(e, x);
  const dmat3 H = -e.Volume * Stress(e, F) * glm::transpose(e.DmInv);
  f[1] = H[0];
  f[2] = H[1];
  f[3] = H[2];
  f[0] = -(H[0] + H[1] + H[2]);
  return e.Volume * EnergyDensity(e, F);
}

Linearization Linearize(const Element& e, const dvec3 x[4])
{
  Linearization l;
  l.F = DeformationGradient(e, x);
  if (e.Model == MaterialModel::NeoHookean)
  {
    l.Cof = Cofactor(l.F);
    l.J = glm::determinant(l.F);
    l.IC = Frobenius(l.F, l.F);
    // The indefinite term lambda' (J - alpha) dCof is kept while it is no
    // larger than the first term's mu' (1 - 1 / (I_C + 1)) (so at rest, where
    // the two are equal); beyond (strong compression, inversion) it is
    // dropped and what is left is positive semi-definite.
    const double alpha = 1 + 0.75 * e.Mu / e.Lambda;
    l.Filtered = std::fabs(e.Lambda * (l.J - alpha)) > 1.05 * e.Mu * (1 - 1 / (l.IC + 1));
  }
  else
  {
    l.R = Rotation(l.F);
  }
  return l;
}

dmat3 StressDifferential(const Element& e, const Linearization& l, const dmat3& dF)
{
  if (e.Model == MaterialModel::NeoHookean)
  {
    const dmat3& F = l.F;
    const double alpha = 1 + 0.75 * e.Mu / e.Lambda;
    const double ic1 = l.IC + 1;
    const dmat3 dCof(glm::cross(dF[1], F[2]) + glm::cross(F[1], dF[2]),
      glm::cross(dF[2], F[0]) + glm::cross(F[2], dF[0]),
      glm::cross(dF[0], F[1]) + glm::cross(F[0], dF[1]));
    return e.Mu * (1 - 1 / ic1) * dF + (2 * e.Mu * Frobenius(F, dF) / (ic1 * ic1)) * F +
      (e.Lambda * Frobenius(l.Cof, dF)) * l.Cof +
      (l.Filtered ? 0.0 : e.Lambda * (l.J - alpha)) * dCof;
  }
  // The warped linear stiffness R (2 mu sym(R^T dF) + lambda tr(R^T dF) I):
  // exact at rest, blind to rotations, positive semi-definite.
  const dmat3 local = glm::transpose(l.R) * dF;
  const dmat3 sym = 0.5 * (local + glm::transpose(local));
  return l.R * (2 * e.Mu * sym) + (e.Lambda * Frobenius(l.R, dF)) * l.R;
}

void AddStiffnessProduct(const Element& e, const Linearization& l, const dvec3 p[4], dvec3 out[4])
{
  const dmat3 dF = EdgeMatrix(p) * e.DmInv;
  const dmat3 H = e.Volume * StressDifferential(e, l, dF) * glm::transpose(e.DmInv);
  out[1] += H[0];
  out[2] += H[1];
  out[3] += H[2];
  out[0] -= H[0] + H[1] + H[2];
}

double DiagonalEstimate(const Element& e, int node)
{
  // Node k's shape-function gradient: row k-1 of DmInv (node 0: minus their sum).
  const dmat3 t = glm::transpose(e.DmInv);
  const dvec3 g = node == 0 ? -(t[0] + t[1] + t[2]) : t[node - 1];
  // The linear-elastic block V (mu |g|^2 I + (mu + lambda) g g^T), its trace / 3.
  double mu = e.Mu, lambda = e.Lambda;
  if (e.Model == MaterialModel::NeoHookean)
  {
    mu = 0.75 * e.Mu;
    lambda = e.Lambda - 5.0 / 6.0 * mu;
  }
  return e.Volume * (mu + (mu + lambda) / 3.0) * glm::dot(g, g);
}
} // namespace fem
} // namespace hss::deform
