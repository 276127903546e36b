#include "hssMeshQuality.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hss::meshing
{
namespace
{
inline void Sub(const double a[3], const double b[3], double r[3])
{
  r[0] = a[0] - b[0];
  r[1] = a[1] - b[1];
  r[2] = a[2] - b[2];
}
inline void Cross(const double a[3], const double b[3], double r[3])
{
  r[0] = a[1] * b[2] - a[2] * b[1];
  r[1] = a[2] * b[0] - a[0] * b[2];
  r[2] = a[0] * b[1] - a[1] * b[0];
}
inline double Dot(const double a[3], const double b[3])
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline double Dist2(const double a[3], const double b[3])
{
  double d[3];
  Sub(a, b, d);
  return Dot(d, d);
}

// |6V| <= 1e-12 * L^3 with L the longest edge.
bool IsDegenerate(double sixV, const double* p[4])
{
  double l2 = 0.0;
  for (int i = 0; i < 4; ++i)
  {
    for (int j = i + 1; j < 4; ++j)
    {
      l2 = std::max(l2, Dist2(p[i], p[j]));
    }
  }
  const double l = std::sqrt(l2);
  return !(std::fabs(sixV) > 1e-12 * l * l * l);
}
}

double SignedTetVolume(const double a[3], const double b[3], const double c[3], const double d[3])
{
  double u[3], v[3], w[3], n[3];
  Sub(b, a, u);
  Sub(c, a, v);
  Sub(d, a, w);
  Cross(u, v, n);
  return Dot(n, w) / 6.0;
}

bool IsDegenerateTet(const double a[3], const double b[3], const double c[3], const double d[3])
{
  const double* p[4] = { a, b, c, d };
  return IsDegenerate(6.0 * SignedTetVolume(a, b, c, d), p);
}

bool TetDihedralAngles(
  const double a[3], const double b[3], const double c[3], const double d[3], double angles[6])
{
  const double* p[4] = { a, b, c, d };
  const double sixV = 6.0 * SignedTetVolume(a, b, c, d);
  if (IsDegenerate(sixV, p))
  {
    return false;
  }
  // Outward-agnostic face normals: face i is opposite vertex i.
  static const int faces[4][3] = { { 1, 2, 3 }, { 0, 2, 3 }, { 0, 1, 3 }, { 0, 1, 2 } };
  double n[4][3];
  for (int f = 0; f < 4; ++f)
  {
    double u[3], v[3], w[3];
    Sub(p[faces[f][1]], p[faces[f][0]], u);
    Sub(p[faces[f][2]], p[faces[f][0]], v);
    Cross(u, v, n[f]);
    // Orient the normal away from the opposite vertex.
    Sub(p[f], p[faces[f][0]], w);
    if (Dot(n[f], w) > 0.0)
    {
      n[f][0] = -n[f][0];
      n[f][1] = -n[f][1];
      n[f][2] = -n[f][2];
    }
    const double len = std::sqrt(Dot(n[f], n[f]));
    if (!(len > 0.0))
    {
      return false;
    }
    n[f][0] /= len;
    n[f][1] /= len;
    n[f][2] /= len;
  }
  // The edge (i, j) is shared by the two faces opposite the other two
  // vertices k, l; its dihedral angle is pi minus the angle between their
  // outward normals.
  static const int edges[6][2] = { { 0, 1 }, { 0, 2 }, { 0, 3 }, { 1, 2 }, { 1, 3 }, { 2, 3 } };
  const double rad2deg = 180.0 / 3.14159265358979323846;
  for (int e = 0; e < 6; ++e)
  {
    int k = -1, l = -1;
    for (int m = 0; m < 4; ++m)
    {
      if (m != edges[e][0] && m != edges[e][1])
      {
        (k < 0 ? k : l) = m;
      }
    }
    const double cosine = std::clamp(-Dot(n[k], n[l]), -1.0, 1.0);
    angles[e] = std::acos(cosine) * rad2deg;
  }
  return true;
}

TetQuality ComputeTetQuality(const double* points, std::int64_t numberOfPoints,
  const std::int64_t* tets, std::int64_t numberOfTets)
{
  TetQuality q;
  q.NumberOfTets = numberOfTets;
  double minAngle = std::numeric_limits<double>::infinity();
  double maxAngle = -std::numeric_limits<double>::infinity();
  double minVolume = std::numeric_limits<double>::infinity();
  for (std::int64_t t = 0; t < numberOfTets; ++t)
  {
    const std::int64_t* ids = tets + 4 * t;
    bool ok = true;
    for (int i = 0; i < 4; ++i)
    {
      ok = ok && ids[i] >= 0 && ids[i] < numberOfPoints;
    }
    if (!ok)
    {
      ++q.BadIds;
      continue;
    }
    const double* p[4] = { points + 3 * ids[0], points + 3 * ids[1], points + 3 * ids[2],
      points + 3 * ids[3] };
    const double v = SignedTetVolume(p[0], p[1], p[2], p[3]);
    minVolume = std::min(minVolume, v);
    q.TotalVolume += v;
    if (IsDegenerate(6.0 * v, p))
    {
      ++q.Degenerate;
      continue;
    }
    if (v < 0.0)
    {
      ++q.Inverted;
    }
    double angles[6];
    if (TetDihedralAngles(p[0], p[1], p[2], p[3], angles))
    {
      for (double a : angles)
      {
        minAngle = std::min(minAngle, a);
        maxAngle = std::max(maxAngle, a);
      }
    }
  }
  if (minAngle <= maxAngle)
  {
    q.MinDihedralDeg = minAngle;
    q.MaxDihedralDeg = maxAngle;
  }
  q.MinVolume = numberOfTets > q.BadIds ? minVolume : 0.0;
  return q;
}
}
