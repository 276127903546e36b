#include "hssTetModel.h"
#include "hssXpbdFemBatch.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <thread>

namespace hss::deform
{
using glm::dvec3;

namespace
{
std::string Lower(const std::string& s)
{
  std::string r;
  for (char c : s)
  {
    r += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return r;
}

struct VolumeGradient
{
  double Volume;
  dvec3 G[4];
};

VolumeGradient TetVolume(const dvec3& x0, const dvec3& x1, const dvec3& x2, const dvec3& x3)
{
  const dvec3 a = x1 - x0, b = x2 - x0, c = x3 - x0;
  VolumeGradient r;
  r.Volume = glm::dot(a, glm::cross(b, c)) / 6.0;
  r.G[1] = glm::cross(b, c) / 6.0;
  r.G[2] = glm::cross(c, a) / 6.0;
  r.G[3] = glm::cross(a, b) / 6.0;
  r.G[0] = -(r.G[1] + r.G[2] + r.G[3]);
  return r;
}

struct AreaGradient
{
  double Area;
  dvec3 G[3];
};

AreaGradient TriArea(const dvec3& x0, const dvec3& x1, const dvec3& x2)
{
  const dvec3 n = glm::cross(x1 - x0, x2 - x0);
  const double len = glm::length(n);
  AreaGradient r;
  r.Area = 0.5 * len;
  if (!(len > 0))
  {
    r.G[0] = r.G[1] = r.G[2] = dvec3(0.0);
    return r;
  }
  const dvec3 u = n / len;
  r.G[0] = 0.5 * glm::cross(u, x2 - x1);
  r.G[1] = 0.5 * glm::cross(u, x0 - x2);
  r.G[2] = 0.5 * glm::cross(u, x1 - x0);
  return r;
}

bool Finite(const dvec3& v)
{
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

double Norm(const std::vector<dvec3>& r)
{
  double s = 0;
  for (const dvec3& v : r)
  {
    s += glm::dot(v, v);
  }
  return std::sqrt(s);
}
} // namespace

const char* IntegratorName(Integrator m)
{
  switch (m)
  {
    case Integrator::XPBD:
      return "xpbd";
    case Integrator::ImplicitEuler:
      return "implicit";
    case Integrator::Verlet:
      return "verlet";
  }
  return "unknown";
}

bool ParseIntegrator(const std::string& name, Integrator& m)
{
  const std::string s = Lower(name);
  if (s == "xpbd")
  {
    m = Integrator::XPBD;
  }
  else if (s == "implicit" || s == "implicit-euler" || s == "backward-euler" || s == "euler")
  {
    m = Integrator::ImplicitEuler;
  }
  else if (s == "verlet" || s == "explicit")
  {
    m = Integrator::Verlet;
  }
  else
  {
    return false;
  }
  return true;
}

int TetModel::AddBody(const double* points, std::int64_t n, const std::int64_t* tets,
  std::int64_t nt, const Material& material, const std::uint8_t* fixed)
{
  Body b;
  b.Offset = static_cast<std::int64_t>(this->X.size());
  b.NumberOfPoints = n;
  b.Mat = material;
  b.LocalTets.assign(tets, tets + 4 * nt);
  const int index = static_cast<int>(this->Bodies.size());
  for (std::int64_t i = 0; i < n; ++i)
  {
    this->X.emplace_back(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
    this->Fixed.push_back(fixed && fixed[i] ? 1 : 0);
    this->VertexBody.push_back(index);
  }
  this->Bodies.push_back(std::move(b));
  this->Finalized = false;
  return index;
}

void TetModel::AddAttachment(std::int64_t i, std::int64_t j, double stiffness)
{
  this->PendingAttach.push_back({ i, j, 0 });
  this->PendingAttachK.push_back(stiffness);
  this->Finalized = false;
}

bool TetModel::Finalize(std::string* error)
{
  auto fail = [error](const std::string& m)
  {
    if (error)
    {
      *error = m;
    }
    return false;
  };
  const std::int64_t n = this->GetNumberOfPoints();
  if (n > 2147483647)
  {
    return fail("tet model: more than 2^31 - 1 points");
  }
  for (const dvec3& x : this->X)
  {
    if (!Finite(x))
    {
      return fail("tet model: a point coordinate is not finite");
    }
  }
  this->X0 = this->X;
  this->V.assign(n, dvec3(0.0));
  this->Mass.assign(n, 0.0);
  this->Edges.clear();
  this->Tets.clear();
  this->Tris.clear();
  this->Degenerate = 0;
  for (int bi = 0; bi < this->GetNumberOfBodies(); ++bi)
  {
    Body& b = this->Bodies[bi];
    const std::int64_t nt = static_cast<std::int64_t>(b.LocalTets.size() / 4);
    if (b.Mat.Density <= 0 || !std::isfinite(b.Mat.Density))
    {
      return fail("tet model: body " + std::to_string(bi) + " has a density that is not > 0");
    }
    double mu, lambda;
    if (b.Mat.Model != MaterialModel::Teschner &&
      !fem::LameParameters(b.Mat.YoungsModulus, b.Mat.PoissonRatio, mu, lambda))
    {
      return fail("tet model: body " + std::to_string(bi) + " (" + MaterialModelName(b.Mat.Model) +
        ") needs a Young's modulus > 0 and a Poisson's ratio in (-1, 0.5), got E = " +
        std::to_string(b.Mat.YoungsModulus) + ", nu = " + std::to_string(b.Mat.PoissonRatio));
    }
    dvec3 lo(1e300), hi(-1e300);
    for (std::int64_t i = 0; i < b.NumberOfPoints; ++i)
    {
      lo = glm::min(lo, this->X[b.Offset + i]);
      hi = glm::max(hi, this->X[b.Offset + i]);
    }
    const double size = b.NumberOfPoints ? glm::length(hi - lo) : 0.0;
    std::map<std::array<std::int64_t, 3>, std::array<std::int64_t, 4>>
      faces; // sorted -> a,b,c,opp / count
    std::map<std::pair<std::int64_t, std::int64_t>, int> edges;
    b.Surface.clear();
    for (std::int64_t t = 0; t < nt; ++t)
    {
      std::int64_t v[4];
      for (int k = 0; k < 4; ++k)
      {
        const std::int64_t id = b.LocalTets[4 * t + k];
        if (id < 0 || id >= b.NumberOfPoints)
        {
          return fail("tet model: body " + std::to_string(bi) + " tet " + std::to_string(t) +
            " references point " + std::to_string(id) + " outside 0.." +
            std::to_string(b.NumberOfPoints - 1));
        }
        v[k] = id + b.Offset;
      }
      const auto vg = TetVolume(this->X[v[0]], this->X[v[1]], this->X[v[2]], this->X[v[3]]);
      double longest = 0;
      for (int a = 0; a < 4; ++a)
      {
        for (int c = a + 1; c < 4; ++c)
        {
          longest = std::max(longest, glm::length(this->X[v[a]] - this->X[v[c]]));
          edges[{ std::min(v[a], v[c]), std::max(v[a], v[c]) }] = 1;
        }
      }
      const double vol = std::fabs(vg.Volume);
      for (int k = 0; k < 4; ++k)
      {
        this->Mass[v[k]] += b.Mat.Density * vol / 4.0;
      }
      if (vol <= 1e-12 * longest * longest * longest || !(vol > 0))
      {
        ++this->Degenerate;
      }
      else
      {
        this->Tets.push_back({ { v[0], v[1], v[2], v[3] }, vg.Volume, 0.0, bi });
        const dvec3 xs[4] = { this->X[v[0]], this->X[v[1]], this->X[v[2]], this->X[v[3]] };
        fem::MakeElement(xs, this->Tets.back().Fem);
      }
      static const int F[4][4] = { { 1, 2, 3, 0 }, { 0, 2, 3, 1 }, { 0, 1, 3, 2 }, { 0, 1, 2, 3 } };
      for (const auto& f : F)
      {
        std::array<std::int64_t, 3> key = { v[f[0]], v[f[1]], v[f[2]] };
        std::sort(key.begin(), key.end());
        auto it = faces.find(key);
        if (it == faces.end())
        {
          faces[key] = { v[f[0]], v[f[1]], v[f[2]], v[f[3]] };
        }
        else
        {
          it->second[3] = -1; // interior face
        }
      }
    }
    for (const auto& kv : faces)
    {
      const auto& f = kv.second;
      if (f[3] < 0)
      {
        continue;
      }
      std::array<std::int64_t, 3> tri = { f[0], f[1], f[2] };
      const dvec3 nrm =
        glm::cross(this->X[tri[1]] - this->X[tri[0]], this->X[tri[2]] - this->X[tri[0]]);
      if (glm::dot(nrm, this->X[f[3]] - this->X[tri[0]]) > 0)
      {
        std::swap(tri[1], tri[2]);
      }
      b.Surface.push_back(tri);
      const double area = 0.5 * glm::length(nrm);
      double longest = 0;
      for (int a = 0; a < 3; ++a)
      {
        longest = std::max(longest, glm::length(this->X[tri[a]] - this->X[tri[(a + 1) % 3]]));
      }
      if (area <= 1e-12 * longest * longest || !(area > 0))
      {
        ++this->Degenerate;
      }
      else
      {
        this->Tris.push_back({ { tri[0], tri[1], tri[2] }, area, 0.0, bi });
      }
    }
    for (const auto& kv : edges)
    {
      const double d0 = glm::length(this->X[kv.first.first] - this->X[kv.first.second]);
      if (d0 <= 1e-9 * size || !(d0 > 0))
      {
        ++this->Degenerate;
        continue;
      }
      this->Edges.push_back({ kv.first.first, kv.first.second, d0, 0.0, bi });
    }
    // Vertices without mass (in no tet, or only in flat tets): the body's mean.
    double sum = 0;
    std::int64_t count = 0;
    for (std::int64_t i = 0; i < b.NumberOfPoints; ++i)
    {
      if (this->Mass[b.Offset + i] > 0)
      {
        sum += this->Mass[b.Offset + i];
        ++count;
      }
    }
    const double fallback = count ? sum / count : b.Mat.Density * size * size * size * 1e-6 + 1e-30;
    for (std::int64_t i = 0; i < b.NumberOfPoints; ++i)
    {
      if (!(this->Mass[b.Offset + i] > 0))
      {
        this->Mass[b.Offset + i] = fallback;
      }
    }
  }
  for (size_t a = 0; a < this->PendingAttach.size(); ++a)
  {
    const auto i = this->PendingAttach[a][0], j = this->PendingAttach[a][1];
    if (i < 0 || j < 0 || i >= n || j >= n || i == j)
    {
      return fail("tet model: attachment between invalid vertices " + std::to_string(i) + " and " +
        std::to_string(j));
    }
    this->Edges.push_back(
      { i, j, glm::length(this->X[i] - this->X[j]), this->PendingAttachK[a], -1 });
  }
  this->InvMass.resize(n);
  for (std::int64_t i = 0; i < n; ++i)
  {
    this->InvMass[i] = this->Fixed[i] ? 0.0 : 1.0 / this->Mass[i];
  }
  this->UpdateStiffness();
  this->BuildIncidence();
  this->Finalized = true;
  return true;
}

void TetModel::BuildIncidence()
{
  // Vertex -> elements, each vertex's range with room to grow (cuts add and
  // remove elements locally, hssTetModelEdit.cxx): an edge is its index, a
  // tet TetCode + index, a triangle TriCode + index.
  const std::int64_t n = this->GetNumberOfPoints();
  const std::int64_t ne = static_cast<std::int64_t>(this->Edges.size());
  const std::int64_t nt = static_cast<std::int64_t>(this->Tets.size());
  const std::int64_t nf = static_cast<std::int64_t>(this->Tris.size());
  auto each = [&](auto&& f)
  {
    for (std::int64_t e = 0; e < ne; ++e)
    {
      f(this->Edges[e].I, e);
      f(this->Edges[e].J, e);
    }
    for (std::int64_t t = 0; t < nt; ++t)
      for (int k = 0; k < 4; ++k)
        f(this->Tets[t].V[k], TetCode + t);
    for (std::int64_t t = 0; t < nf; ++t)
      for (int k = 0; k < 3; ++k)
        f(this->Tris[t].V[k], TriCode + t);
  };
  this->IncidenceCount.assign(n, 0);
  each([&](std::int64_t v, std::int64_t) { ++this->IncidenceCount[v]; });
  bool editable = false;
  for (const Body& b : this->Bodies)
  {
    editable = editable || b.Reserve > 0;
  }
  this->IncidenceStart.assign(n + 1, 0);
  for (std::int64_t i = 0; i < n; ++i)
  {
    // Room: none without cutting; else a third more, and a new point's worth
    // for a reserve point (an edge split gives it about 30 elements).
    const std::int64_t c = this->IncidenceCount[i];
    const std::int64_t room = !editable ? 0 : (c == 0 ? 48 : 8 + c / 3);
    this->IncidenceStart[i + 1] = this->IncidenceStart[i] + c + room;
  }
  this->IncidenceRoom.resize(n);
  for (std::int64_t i = 0; i < n; ++i)
  {
    this->IncidenceRoom[i] = this->IncidenceStart[i + 1] - this->IncidenceStart[i];
  }
  this->Incidence.assign(this->IncidenceStart[n], -1);
  if (editable)
  {
    // Ranges that fill up move to the end: room for a tenth of them.
    this->Incidence.reserve(this->Incidence.size() + this->Incidence.size() / 10 + 1024);
  }
  std::fill(this->IncidenceCount.begin(), this->IncidenceCount.end(), 0);
  each([&](std::int64_t v, std::int64_t e)
    { this->Incidence[this->IncidenceStart[v] + this->IncidenceCount[v]++] = e; });
  this->EdgeStamp.assign(ne, 0);
  this->TetStamp.assign(nt, 0);
  this->TriStamp.assign(nf, 0);
  this->VertexStamp.assign(n, 0);
  this->Stamp = 0;
}

double TetModel::ElementEnergy(std::int64_t e) const
{
  if (e < TetCode)
  {
    const Edge& ed = this->Edges[e];
    const double L = glm::length(this->X[ed.J] - this->X[ed.I]);
    return 0.5 * ed.Spring * (L - ed.Rest) * (L - ed.Rest);
  }
  if (e < TriCode)
  {
    const Tet& t = this->Tets[e - TetCode];
    if (t.IsFem)
    {
      const dvec3 xs[4] = { this->X[t.V[0]], this->X[t.V[1]], this->X[t.V[2]], this->X[t.V[3]] };
      return fem::Energy(t.Fem, xs);
    }
    const auto vg = TetVolume(this->X[t.V[0]], this->X[t.V[1]], this->X[t.V[2]], this->X[t.V[3]]);
    const double C = (vg.Volume - t.Rest) / t.Rest;
    return 0.5 * t.Kappa * C * C;
  }
  const Tri& t = this->Tris[e - TriCode];
  const auto ag = TriArea(this->X[t.V[0]], this->X[t.V[1]], this->X[t.V[2]]);
  const double C = (ag.Area - t.Rest) / t.Rest;
  return 0.5 * t.Kappa * C * C;
}

double TetModel::LocalEnergy(const std::int64_t* ids, size_t count) const
{
  if (!this->Finalized)
  {
    return 0.0;
  }
  if (++this->Stamp == 0)
  {
    for (auto* st : { &this->EdgeStamp, &this->TetStamp, &this->TriStamp, &this->VertexStamp })
    {
      std::fill(st->begin(), st->end(), 0);
    }
    this->Stamp = 1;
  }
  double e = 0;
  const std::int64_t n = this->GetNumberOfPoints();
  for (size_t i = 0; i < count; ++i)
  {
    const std::int64_t v = ids[i];
    if (v < 0 || v >= n)
    {
      continue;
    }
    const std::int64_t* inc = this->Incidence.data() + this->IncidenceStart[v];
    for (std::int64_t k = 0; k < this->IncidenceCount[v]; ++k)
    {
      const std::int64_t el = inc[k];
      std::uint32_t& stamp = el < TetCode ? this->EdgeStamp[el]
        : el < TriCode                    ? this->TetStamp[el - TetCode]
                                          : this->TriStamp[el - TriCode];
      if (stamp != this->Stamp)
      {
        stamp = this->Stamp;
        e += this->ElementEnergy(el);
      }
    }
    if (this->VertexStamp[v] != this->Stamp) // kinetic energy once per vertex
    {
      this->VertexStamp[v] = this->Stamp;
      if (!this->Fixed[v])
      {
        e += 0.5 * this->Mass[v] * glm::dot(this->V[v], this->V[v]);
      }
    }
  }
  return e;
}

void TetModel::ComputeElasticForcesAt(
  const std::int64_t* ids, size_t count, std::vector<glm::dvec3>& out) const
{
  out.assign(count, dvec3(0.0));
  if (!this->Finalized)
  {
    return;
  }
  const std::int64_t n = this->GetNumberOfPoints();
  for (size_t i = 0; i < count; ++i)
  {
    const std::int64_t v = ids[i];
    if (v < 0 || v >= n)
    {
      continue;
    }
    dvec3 f(0.0);
    const std::int64_t* inc = this->Incidence.data() + this->IncidenceStart[v];
    for (std::int64_t k = 0; k < this->IncidenceCount[v]; ++k)
    {
      const std::int64_t el = inc[k];
      if (el < TetCode)
      {
        const Edge& e = this->Edges[el];
        const dvec3 d = this->X[e.J] - this->X[e.I];
        const double L = glm::length(d);
        if (L > 0)
        {
          const dvec3 fi = (e.Spring * (L - e.Rest) / L) * d;
          f += e.I == v ? fi : -fi;
        }
      }
      else if (el < TriCode)
      {
        const Tet& t = this->Tets[el - TetCode];
        if (t.IsFem)
        {
          const dvec3 xs[4] = { this->X[t.V[0]], this->X[t.V[1]], this->X[t.V[2]],
            this->X[t.V[3]] };
          dvec3 fs[4];
          fem::Forces(t.Fem, xs, fs);
          for (int k = 0; k < 4; ++k)
          {
            if (t.V[k] == v)
            {
              f += fs[k];
            }
          }
          continue;
        }
        const auto vg =
          TetVolume(this->X[t.V[0]], this->X[t.V[1]], this->X[t.V[2]], this->X[t.V[3]]);
        const double C = (vg.Volume - t.Rest) / t.Rest;
        for (int k = 0; k < 4; ++k)
        {
          if (t.V[k] == v)
          {
            f -= (t.Kappa * C / t.Rest) * vg.G[k];
          }
        }
      }
      else
      {
        const Tri& t = this->Tris[el - TriCode];
        const auto ag = TriArea(this->X[t.V[0]], this->X[t.V[1]], this->X[t.V[2]]);
        const double C = (ag.Area - t.Rest) / t.Rest;
        for (int k = 0; k < 3; ++k)
        {
          if (t.V[k] == v)
          {
            f -= (t.Kappa * C / t.Rest) * ag.G[k];
          }
        }
      }
    }
    out[i] = f;
  }
}

void TetModel::SetBodyMaterial(int body, const Material& m)
{
  double mu, lambda;
  if (m.Model != MaterialModel::Teschner &&
    !fem::LameParameters(m.YoungsModulus, m.PoissonRatio, mu, lambda))
  {
    return; // invalid (E, nu): the body keeps its material
  }
  const double oldDensity = this->Bodies[body].Mat.Density;
  this->Bodies[body].Mat = m;
  if (this->Finalized && m.Density != oldDensity && m.Density > 0)
  {
    const Body& b = this->Bodies[body];
    for (std::int64_t i = b.Offset; i < b.Offset + b.NumberOfPoints; ++i)
    {
      this->Mass[i] *= m.Density / oldDensity;
      this->InvMass[i] = this->Fixed[i] ? 0.0 : 1.0 / this->Mass[i];
    }
  }
  this->UpdateStiffness();
}

void TetModel::RefreshEdge(size_t c)
{
  // Compliance 1 / kappa (0 stiffness: the constraint is off, WSum 0).
  Edge& e = this->Edges[c];
  const auto& w = this->InvMass;
  if (e.Body >= 0)
  {
    const Material& m = this->Bodies[e.Body].Mat;
    e.Spring = m.Model == MaterialModel::Teschner ? m.DistanceStiffness * e.Rest : 0.0;
  }
  e.Compliance = e.Spring > 0 ? 1.0 / e.Spring : 0.0;
  e.WSum = e.Spring > 0 && w.size() == this->X.size() ? w[e.I] + w[e.J] : 0.0;
}

void TetModel::RefreshTet(size_t c)
{
  Tet& t = this->Tets[c];
  const auto& w = this->InvMass;
  const Material& m = this->Bodies[t.Body].Mat;
  t.IsFem = fem::SetMaterial(t.Fem, m.Model, m.YoungsModulus, m.PoissonRatio);
  t.Kappa = t.IsFem ? 0.0 : m.VolumeStiffness * std::fabs(t.Rest);
  t.Compliance = t.Kappa > 0 ? 1.0 / t.Kappa : 0.0;
  t.InvRest6 = 1.0 / (6.0 * t.Rest);
  const bool free = w.size() == this->X.size() &&
    (w[t.V[0]] > 0 || w[t.V[1]] > 0 || w[t.V[2]] > 0 || w[t.V[3]] > 0);
  t.Movable = t.Kappa > 0 && free;
}

void TetModel::RefreshTri(size_t c)
{
  Tri& t = this->Tris[c];
  const auto& w = this->InvMass;
  const Material& m = this->Bodies[t.Body].Mat;
  t.Kappa = m.Model == MaterialModel::Teschner ? m.AreaStiffness * std::pow(t.Rest, 1.5) : 0.0;
  t.Compliance = t.Kappa > 0 ? 1.0 / t.Kappa : 0.0;
  t.InvRest = 1.0 / t.Rest;
  t.Movable =
    t.Kappa > 0 && w.size() == this->X.size() && (w[t.V[0]] > 0 || w[t.V[1]] > 0 || w[t.V[2]] > 0);
}

bool TetModel::FemMovable(size_t c) const
{
  const Tet& t = this->Tets[c];
  const auto& w = this->InvMass;
  return t.IsFem && w.size() == this->X.size() &&
    (w[t.V[0]] > 0 || w[t.V[1]] > 0 || w[t.V[2]] > 0 || w[t.V[3]] > 0);
}

void TetModel::UpdateStiffness()
{
  this->HasFem = false;
  for (size_t c = 0; c < this->Edges.size(); ++c)
  {
    this->RefreshEdge(c);
  }
  for (size_t c = 0; c < this->Tets.size(); ++c)
  {
    this->RefreshTet(c);
    this->HasFem = this->HasFem || this->Tets[c].IsFem;
  }
  for (size_t c = 0; c < this->Tris.size(); ++c)
  {
    this->RefreshTri(c);
  }
  // Packed copies for the XPBD loop: 32-bit ids, only what it reads, only
  // constraints that can move something; each element knows its packed
  // index (-1: none) so that topology edits can keep them up to date.
  this->EdgeStepH = 0;
  this->LambdaH = 0; // the multipliers belong to the old compliances
  this->HotEdges.clear();
  this->HotTets.clear();
  this->HotTris.clear();
  this->HotFems.clear();
  this->EdgeGroups = this->TetGroups = this->TriGroups = this->FemGroups = xpbd::Groups{};
  this->FemBatched = xpbd::Groups{};
  this->FemRest.clear();
  this->FemRestBase = xpbd::Groups{};
  this->HotEdgeOf.clear();
  this->HotTetOf.clear();
  this->HotFemOf.clear();
  this->HotTriOf.clear();
  this->EdgeHot.assign(this->Edges.size(), -1);
  this->TetHot.assign(this->Tets.size(), -1);
  this->TetFem.assign(this->Tets.size(), -1);
  this->TriHot.assign(this->Tris.size(), -1);
  if (this->InvMass.size() != this->X.size())
  {
    return;
  }
  this->Slot.resize(this->X.size());
  std::iota(this->Slot.begin(), this->Slot.end(), 0);
  this->SlotVertex = this->Slot;
  this->VertexPart.clear();
  for (size_t c = 0; c < this->Edges.size(); ++c)
  {
    this->SyncEdge(c);
  }
  for (size_t c = 0; c < this->Tets.size(); ++c)
  {
    this->SyncTet(c);
  }
  for (size_t c = 0; c < this->Tris.size(); ++c)
  {
    this->SyncTri(c);
  }
  this->ScheduleXPBD();
}

double TetModel::VertexDamping(std::int64_t i) const
{
  return this->Bodies[this->VertexBody[i]].Mat.Damping;
}

glm::dvec3 TetModel::AnchorForce(const Anchor& a) const
{
  dvec3 p(0.0), v(0.0);
  for (int k = 0; k < 4; ++k)
  {
    if (a.Vertex[k] >= 0)
    {
      p += a.Weight[k] * this->X[a.Vertex[k]];
      v += a.Weight[k] * this->V[a.Vertex[k]];
    }
  }
  if (a.Type == Anchor::ZeroLength)
  {
    return -a.Stiffness * (p - a.Target);
  }
  if (a.Type == Anchor::Contact)
  {
    return dvec3(0.0); // no spring: its force is the solve's (AnchorAppliedForce)
  }
  const double g = glm::dot(a.Direction, p - a.Target);
  if (g >= 0)
  {
    return dvec3(0.0);
  }
  return (a.Stiffness * -g - a.Damping * glm::dot(a.Direction, v)) * a.Direction;
}

void TetModel::ComputeElasticForces(std::vector<glm::dvec3>& f) const
{
  f.assign(this->X.size(), dvec3(0.0));
  for (const Edge& e : this->Edges)
  {
    const dvec3 d = this->X[e.J] - this->X[e.I];
    const double L = glm::length(d);
    if (!(L > 0))
    {
      continue;
    }
    const dvec3 fi = (e.Spring * (L - e.Rest) / L) * d;
    f[e.I] += fi;
    f[e.J] -= fi;
  }
  for (const Tet& t : this->Tets)
  {
    if (t.IsFem)
    {
      const dvec3 xs[4] = { this->X[t.V[0]], this->X[t.V[1]], this->X[t.V[2]], this->X[t.V[3]] };
      dvec3 fs[4];
      fem::Forces(t.Fem, xs, fs);
      for (int k = 0; k < 4; ++k)
      {
        f[t.V[k]] += fs[k];
      }
      continue;
    }
    const auto vg = TetVolume(this->X[t.V[0]], this->X[t.V[1]], this->X[t.V[2]], this->X[t.V[3]]);
    const double C = (vg.Volume - t.Rest) / t.Rest;
    for (int k = 0; k < 4; ++k)
    {
      f[t.V[k]] -= (t.Kappa * C / t.Rest) * vg.G[k];
    }
  }
  for (const Tri& t : this->Tris)
  {
    const auto ag = TriArea(this->X[t.V[0]], this->X[t.V[1]], this->X[t.V[2]]);
    const double C = (ag.Area - t.Rest) / t.Rest;
    for (int k = 0; k < 3; ++k)
    {
      f[t.V[k]] -= (t.Kappa * C / t.Rest) * ag.G[k];
    }
  }
}

double TetModel::PotentialEnergy() const
{
  double e = 0;
  for (std::int64_t c = 0; c < static_cast<std::int64_t>(this->Edges.size()); ++c)
  {
    e += this->ElementEnergy(c);
  }
  for (std::int64_t c = 0; c < static_cast<std::int64_t>(this->Tets.size()); ++c)
  {
    e += this->ElementEnergy(TetCode + c);
  }
  for (std::int64_t c = 0; c < static_cast<std::int64_t>(this->Tris.size()); ++c)
  {
    e += this->ElementEnergy(TriCode + c);
  }
  return e;
}

double TetModel::ForceEnergy() const
{
  if (!(this->LambdaH > 0))
  {
    return -1;
  }
  const size_t ne = this->HotEdges.size(), nt = this->HotTets.size(), nf = this->HotTris.size();
  if (this->Lambda.size() < ne + nt + nf)
  {
    return -1;
  }
  // f = lambda / h^2; 1/2 alpha f^2 per constraint.
  const double invH4 = 1.0 / (this->LambdaH * this->LambdaH * this->LambdaH * this->LambdaH);
  double e = 0;
  for (size_t c = 0; c < ne; ++c)
  {
    e += this->HotEdges[c].Compliance * this->Lambda[c] * this->Lambda[c];
  }
  for (size_t c = 0; c < nt; ++c)
  {
    e += this->HotTets[c].Compliance * this->Lambda[ne + c] * this->Lambda[ne + c];
  }
  for (size_t c = 0; c < nf; ++c)
  {
    e += this->HotTris[c].Compliance * this->Lambda[ne + nt + c] * this->Lambda[ne + nt + c];
  }
  const size_t fem = ne + nt + nf + this->Anchors.size();
  for (size_t c = 0; fem + c < this->Lambda.size() && c < this->HotFems.size(); ++c)
  {
    e += this->Lambda[fem + c] * this->Lambda[fem + c]; // compliance 1
  }
  return 0.5 * e * invH4;
}

double TetModel::KineticEnergy() const
{
  double e = 0;
  this->ForLiveVertices(
    [&](size_t begin, size_t end)
    {
      for (size_t i = begin; i < end; ++i)
      {
        if (!this->Fixed[i])
        {
          e += 0.5 * this->Mass[i] * glm::dot(this->V[i], this->V[i]);
        }
      }
    });
  return e;
}

double TetModel::MaxDisplacement() const
{
  double m = 0;
  for (size_t i = 0; i < this->X.size(); ++i)
  {
    m = std::max(m, glm::length(this->X[i] - this->X0[i]));
  }
  return m;
}

bool TetModel::IsFinite() const
{
  for (size_t i = 0; i < this->X.size(); ++i)
  {
    if (!Finite(this->X[i]) || !Finite(this->V[i]))
    {
      return false;
    }
  }
  return true;
}

void TetModel::ResetToRest()
{
  this->X = this->X0;
  std::fill(this->V.begin(), this->V.end(), dvec3(0.0));
  this->LambdaH = 0;
}

void TetModel::Step(double dt, const glm::dvec3* external)
{
  if (!this->Finalized || !(dt > 0) || !std::isfinite(dt))
  {
    return;
  }
  const int sub = std::max(1, this->Settings.Substeps);
  const double h = dt / sub;
  if (this->Settings.Method != Integrator::XPBD)
  {
    this->LambdaH = 0; // no multipliers of this state
  }
  this->AnchorImpulse.assign(this->Anchors.size(), dvec3(0.0));
  for (int s = 0; s < sub; ++s)
  {
    switch (this->Settings.Method)
    {
      case Integrator::XPBD:
        this->StepXPBD(h, external);
        break;
      case Integrator::ImplicitEuler:
        this->StepImplicit(h, external);
        // backward Euler: the force at the end of the step (a contact's: the
        // constraint force of the solve)
        for (size_t a = 0; a < this->Anchors.size(); ++a)
        {
          this->AnchorImpulse[a] += h *
            (this->Anchors[a].Type == Anchor::Contact ? this->ContactAnchorForce[a]
                                                      : this->AnchorForce(this->Anchors[a]));
        }
        break;
      case Integrator::Verlet:
        for (size_t a = 0; a < this->Anchors.size(); ++a)
        {
          this->AnchorImpulse[a] += h * this->AnchorForce(this->Anchors[a]);
        }
        this->StepVerlet(h, external);
        break;
    }
  }
}

void TetModel::AddForces(std::vector<glm::dvec3>& f, const glm::dvec3* external, bool anchors) const
{
  this->ComputeElasticForces(f);
  if (external)
  {
    for (size_t i = 0; i < f.size(); ++i)
    {
      f[i] += external[i];
    }
  }
  if (anchors)
  {
    for (const Anchor& a : this->Anchors)
    {
      const dvec3 fa = this->AnchorForce(a);
      for (int k = 0; k < 4; ++k)
      {
        if (a.Vertex[k] >= 0)
        {
          f[a.Vertex[k]] += a.Weight[k] * fa;
        }
      }
    }
  }
}

void TetModel::StepVerlet(double h, const glm::dvec3* external)
{
  this->AddForces(this->F, external, true);
  for (size_t i = 0; i < this->X.size(); ++i)
  {
    if (this->InvMass[i] == 0)
    {
      this->V[i] = dvec3(0.0);
      continue;
    }
    this->V[i] =
      (this->V[i] + h * this->InvMass[i] * this->F[i]) / (1.0 + h * this->VertexDamping(i));
    this->X[i] += h * this->V[i];
  }
}

bool TetModel::SweepsInParallel() const
{
  static const bool cpus = std::thread::hardware_concurrency() > 1;
  const size_t inParts = this->EdgeGroups[xpbd::Parts] + this->TetGroups[xpbd::Parts] +
    this->TriGroups[xpbd::Parts] + this->FemGroups[xpbd::Parts];
  return this->Settings.Threads != 1 && this->Settings.Method == Integrator::XPBD && cpus &&
    inParts >= 2048;
}

void TetModel::PrepareStep()
{
  if (this->Partner.P && this->SweepsInParallel())
  {
    this->Partner.P->Wake();
  }
}

std::uint64_t TetModel::GetSweepsShared() const
{
  return this->Partner.P ? this->Partner.P->GetShared() : 0;
}

std::uint64_t TetModel::GetSweepsAlone() const
{
  return this->Partner.P ? this->Partner.P->GetAlone() : 0;
}

void TetModel::StepXPBD(double h, const glm::dvec3* external)
{
  // Gauss-Seidel over the constraints, each written out with its constant
  // parts (inverse masses, compliance) precomputed by UpdateStiffness().
  const size_t n = this->X.size();
  dvec3* const x = this->X.data();
  const double* const w = this->InvMass.data();
  // The cut reserve's vertices are fixed and at rest: the per-vertex loops
  // skip them (LiveVertices, LiveSlots).
  if (this->LiveFor != n)
  {
    this->UpdateLiveRanges();
  }
  this->Xp.resize(n);
  for (size_t b = 0; b < this->LiveVertices.size(); ++b)
  {
    const LiveRange& r = this->LiveVertices[b];
    std::copy(x + r.Begin, x + r.End, this->Xp.begin() + static_cast<std::ptrdiff_t>(r.Begin));
    const double damping = this->Bodies[b].Mat.Damping; // VertexDamping(i) of its vertices
    for (size_t i = r.Begin; i < r.End; ++i)
    {
      if (w[i] == 0)
      {
        this->V[i] = dvec3(0.0);
        continue;
      }
      this->V[i] /= (1.0 + h * damping);
      if (external)
      {
        this->V[i] += h * w[i] * external[i];
      }
      x[i] += h * this->V[i];
    }
  }
  // The packed, movable-only constraint arrays (see UpdateStiffness).
  const size_t ne = this->HotEdges.size(), nt = this->HotTets.size(), nf = this->HotTris.size();
  const size_t nfem = this->HotFems.size();
  this->Lambda.assign(ne + nt + nf + this->Anchors.size() + nfem, 0.0);
  double* const lambdaE = this->Lambda.data();
  double* const lambdaT = lambdaE + ne;
  double* const lambdaF = lambdaT + nt;
  double* const lambdaA = lambdaF + nf;
  double* const lambdaFem = lambdaA + this->Anchors.size();
  const double invH2 = 1.0 / (h * h);
  const HotEdge* const edges = this->HotEdges.data();
  const HotTet* const tets = this->HotTets.data();
  const HotTri* const tris = this->HotTris.data();
  const HotFem* const fems = this->HotFems.data();
  // Per-edge alpha and 1 / (w_i + w_j + alpha): constant while h is.
  if (this->EdgeStepH != h || this->EdgeFactors.size() != 2 * ne)
  {
    this->EdgeFactors.resize(2 * ne);
    for (size_t c = 0; c < ne; ++c)
    {
      const double alpha = edges[c].Compliance * invH2;
      this->EdgeFactors[2 * c] = alpha;
      this->EdgeFactors[2 * c + 1] =
        edges[c].WSum + alpha > 0 ? 1.0 / (edges[c].WSum + alpha) : 0.0; // 0: a hole
    }
    this->EdgeStepH = h;
  }
  const double* const ef = this->EdgeFactors.data();
  auto projectAnchors = [&]()
  {
    for (size_t c = 0; c < this->Anchors.size(); ++c)
    {
      const Anchor& a = this->Anchors[c];
      if (!(a.Stiffness > 0))
      {
        continue;
      }
      dvec3 p(0.0);
      double ws = 0;
      for (int k = 0; k < 4; ++k)
      {
        if (a.Vertex[k] >= 0)
        {
          p += a.Weight[k] * x[a.Vertex[k]];
          ws += w[a.Vertex[k]] * a.Weight[k] * a.Weight[k];
        }
      }
      dvec3 g;
      double C = 0;
      if (a.Type == Anchor::ZeroLength)
      {
        const dvec3 d = p - a.Target;
        C = glm::length(d);
        if (!(C > 0))
        {
          continue;
        }
        g = d / C;
      }
      else
      {
        C = glm::dot(a.Direction, p - a.Target);
        if (C >= 0)
        {
          continue;
        }
        g = a.Direction;
      }
      const double alpha = invH2 / a.Stiffness;
      const double dl = (-C - alpha * lambdaA[c]) / (ws + alpha);
      if (!std::isfinite(dl))
      {
        continue;
      }
      lambdaA[c] += dl;
      this->AnchorImpulse[c] += (dl / h) * g; // force dl g / h^2 over h
      for (int k = 0; k < 4; ++k)
      {
        if (a.Vertex[k] >= 0)
        {
          x[a.Vertex[k]] += (w[a.Vertex[k]] * a.Weight[k] * dl) * g;
        }
      }
    }
  };
  // The two parts of the schedule touch disjoint vertices and multipliers:
  // on two threads at once, or one after the other (the same result); then
  // the serial group (hssXpbdKernels.h). Anchors are serial.
  // A group's FEM tets: its batches, then the rest (hssXpbdFemBatch.h).
  // The sweep runs on the positions by slot (hssTetModel.h, Slot); the
  // anchors on the vertices' own.
  const size_t slots = this->SlotVertex.size();
  this->SlotX.resize(slots);
  this->SlotW.resize(slots);
  for (const LiveRange& r : this->LiveSlots)
  {
    for (size_t s = r.Begin; s < r.End; ++s)
    {
      this->SlotW[s] = w[this->SlotVertex[s]];
    }
  }
  dvec3* const xs = this->SlotX.data();
  const double* const ws = this->SlotW.data();
  auto sweep = [&](size_t e0, size_t e1, size_t t0, size_t t1, size_t f0, size_t f1, size_t m0,
                 size_t mb, size_t m1, const xpbd::FemBatchRest* rest)
  {
    xpbd::ProjectEdges(edges, ef, lambdaE, e0, e1, xs, ws);
    xpbd::ProjectTets(tets, invH2, lambdaT, t0, t1, xs, ws);
    xpbd::ProjectTris(tris, invH2, lambdaF, f0, f1, xs, ws);
    xpbd::ProjectFemBatches(fems, rest, invH2, lambdaFem, m0, mb, xs, ws);
    xpbd::ProjectFemTets(fems, invH2, lambdaFem, mb, m1, xs, ws);
  };
  const xpbd::FemBatchRest* const rest = this->FemRest.data();
  auto sweepPart = [&](int p)
  {
    sweep(this->EdgeGroups[p], this->EdgeGroups[p + 1], this->TetGroups[p], this->TetGroups[p + 1],
      this->TriGroups[p], this->TriGroups[p + 1], this->FemGroups[p],
      this->FemGroups[p] + this->FemBatched[p], this->FemGroups[p + 1],
      rest + this->FemRestBase[p]);
  };
  const bool parallel = this->SweepsInParallel();
  if (parallel && !this->Partner.P)
  {
    this->Partner.P = std::make_unique<SweepPartner>();
  }
  auto part = [&](int p) { sweepPart(p); };
  for (int it = 0; it < std::max(1, this->Settings.Iterations); ++it)
  {
    projectAnchors();
    for (const LiveRange& r : this->LiveSlots)
    {
      for (size_t s = r.Begin; s < r.End; ++s)
      {
        xs[s] = x[this->SlotVertex[s]];
      }
    }
    if (parallel)
    {
      static_assert(xpbd::Parts == 2, "the partner runs part 1");
      this->Partner.P->Run(part);
    }
    else
    {
      for (int p = 0; p < xpbd::Parts; ++p)
      {
        sweepPart(p);
      }
    }
    sweep(this->EdgeGroups[xpbd::Parts], ne, this->TetGroups[xpbd::Parts], nt,
      this->TriGroups[xpbd::Parts], nf, this->FemGroups[xpbd::Parts],
      this->FemGroups[xpbd::Parts] + this->FemBatched[xpbd::Parts], nfem,
      rest + this->FemRestBase[xpbd::Parts]);
    for (const LiveRange& r : this->LiveSlots)
    {
      for (size_t s = r.Begin; s < r.End; ++s)
      {
        x[this->SlotVertex[s]] = xs[s];
      }
    }
  }
  this->LambdaH = h;
  const double invH = 1.0 / h;
  for (const LiveRange& r : this->LiveVertices)
  {
    for (size_t i = r.Begin; i < r.End; ++i)
    {
      this->V[i] = (x[i] - this->Xp[i]) * invH;
    }
  }
  // Penalty damping along the contact normal (implicit, unconditionally stable).
  for (const Anchor& a : this->Anchors)
  {
    if (a.Type != Anchor::Normal || a.Damping <= 0)
    {
      continue;
    }
    for (int k = 0; k < 4; ++k)
    {
      const std::int64_t i = a.Vertex[k];
      if (i >= 0 && w[i] > 0)
      {
        const double vn = glm::dot(this->V[i], a.Direction);
        const double keep = 1.0 / (1.0 + h * a.Damping * a.Weight[k] * w[i]);
        this->V[i] -= (1.0 - keep) * vn * a.Direction;
      }
    }
  }
}

void TetModel::UpdateStiffnessGeometry()
{
  this->EdgeU.resize(this->Edges.size());
  this->EdgeT.resize(this->Edges.size());
  for (size_t c = 0; c < this->Edges.size(); ++c)
  {
    const Edge& e = this->Edges[c];
    const dvec3 d = this->X[e.J] - this->X[e.I];
    const double L = glm::length(d);
    if (!(L > 0))
    {
      this->EdgeT[c] = -1;
      continue;
    }
    this->EdgeU[c] = d / L;
    this->EdgeT[c] = std::max(0.0, 1.0 - e.Rest / L); // clamped: positive semi-definite
  }
  this->TetG.resize(this->Tets.size());
  for (size_t c = 0; c < this->Tets.size(); ++c)
  {
    const Tet& t = this->Tets[c];
    const auto vg = TetVolume(this->X[t.V[0]], this->X[t.V[1]], this->X[t.V[2]], this->X[t.V[3]]);
    std::copy(vg.G, vg.G + 4, this->TetG[c].begin());
  }
  this->FemL.resize(this->HasFem ? this->Tets.size() : 0);
  for (size_t c = 0; c < this->FemL.size(); ++c)
  {
    const Tet& t = this->Tets[c];
    if (t.IsFem)
    {
      const dvec3 xs[4] = { this->X[t.V[0]], this->X[t.V[1]], this->X[t.V[2]], this->X[t.V[3]] };
      this->FemL[c] = fem::Linearize(t.Fem, xs);
    }
  }
  this->TriG.resize(this->Tris.size());
  for (size_t c = 0; c < this->Tris.size(); ++c)
  {
    const Tri& t = this->Tris[c];
    const auto ag = TriArea(this->X[t.V[0]], this->X[t.V[1]], this->X[t.V[2]]);
    std::copy(ag.G, ag.G + 3, this->TriG[c].begin());
  }
}

void TetModel::MultiplyStiffness(
  const std::vector<glm::dvec3>& p, std::vector<glm::dvec3>& out) const
{
  out.assign(p.size(), dvec3(0.0));
  for (size_t c = 0; c < this->Edges.size(); ++c)
  {
    const Edge& e = this->Edges[c];
    const double t = this->EdgeT[c];
    if (t < 0)
    {
      continue;
    }
    const dvec3& u = this->EdgeU[c];
    const dvec3 dp = p[e.J] - p[e.I];
    const dvec3 kd = e.Spring * (glm::dot(u, dp) * u + t * (dp - glm::dot(u, dp) * u));
    out[e.J] += kd;
    out[e.I] -= kd;
  }
  for (size_t c = 0; c < this->Tets.size(); ++c)
  {
    const Tet& t = this->Tets[c];
    if (t.IsFem)
    {
      const dvec3 ps[4] = { p[t.V[0]], p[t.V[1]], p[t.V[2]], p[t.V[3]] };
      dvec3 o[4] = { dvec3(0.0), dvec3(0.0), dvec3(0.0), dvec3(0.0) };
      fem::AddStiffnessProduct(t.Fem, this->FemL[c], ps, o);
      for (int k = 0; k < 4; ++k)
      {
        out[t.V[k]] += o[k];
      }
      continue;
    }
    const auto& G = this->TetG[c];
    double gp = 0;
    for (int k = 0; k < 4; ++k)
    {
      gp += glm::dot(G[k], p[t.V[k]]);
    }
    const double s = t.Kappa * gp / (t.Rest * t.Rest);
    for (int k = 0; k < 4; ++k)
    {
      out[t.V[k]] += s * G[k];
    }
  }
  for (size_t c = 0; c < this->Tris.size(); ++c)
  {
    const Tri& t = this->Tris[c];
    const auto& G = this->TriG[c];
    double gp = 0;
    for (int k = 0; k < 3; ++k)
    {
      gp += glm::dot(G[k], p[t.V[k]]);
    }
    const double s = t.Kappa * gp / (t.Rest * t.Rest);
    for (int k = 0; k < 3; ++k)
    {
      out[t.V[k]] += s * G[k];
    }
  }
  for (const Anchor& a : this->Anchors)
  {
    if (a.Type == Anchor::Contact)
    {
      continue; // a constraint of the solve, not a spring
    }
    dvec3 pp(0.0), x(0.0);
    for (int k = 0; k < 4; ++k)
    {
      if (a.Vertex[k] >= 0)
      {
        pp += a.Weight[k] * p[a.Vertex[k]];
        x += a.Weight[k] * this->X[a.Vertex[k]];
      }
    }
    dvec3 kp;
    if (a.Type == Anchor::ZeroLength)
    {
      kp = a.Stiffness * pp;
    }
    else
    {
      if (glm::dot(a.Direction, x - a.Target) >= 0)
      {
        continue;
      }
      kp = a.Stiffness * glm::dot(a.Direction, pp) * a.Direction;
    }
    for (int k = 0; k < 4; ++k)
    {
      if (a.Vertex[k] >= 0)
      {
        out[a.Vertex[k]] += a.Weight[k] * kp;
      }
    }
  }
}

void TetModel::StiffnessDiagonal(std::vector<double>& diag) const
{
  diag.assign(this->X.size(), 0.0);
  for (const Edge& e : this->Edges)
  {
    diag[e.I] += e.Spring;
    diag[e.J] += e.Spring;
  }
  for (size_t c = 0; c < this->Tets.size(); ++c)
  {
    const Tet& t = this->Tets[c];
    for (int k = 0; k < 4; ++k)
    {
      diag[t.V[k]] += t.IsFem
        ? fem::DiagonalEstimate(t.Fem, k)
        : t.Kappa * glm::dot(this->TetG[c][k], this->TetG[c][k]) / (3.0 * t.Rest * t.Rest);
    }
  }
  for (const Anchor& a : this->Anchors)
  {
    if (a.Type == Anchor::Contact)
    {
      continue;
    }
    for (int k = 0; k < 4; ++k)
    {
      if (a.Vertex[k] >= 0)
      {
        diag[a.Vertex[k]] += a.Stiffness * a.Weight[k] * a.Weight[k];
      }
    }
  }
}

template<class Apply>
int TetModel::ConjugateGradient(Apply&& apply, const std::vector<double>& diag,
  std::vector<glm::dvec3>& r, std::vector<glm::dvec3>& x, double tol, int maxIt)
{
  const size_t n = r.size();
  x.assign(n, dvec3(0.0));
  std::vector<glm::dvec3>& z = this->Z;
  std::vector<glm::dvec3>& p = this->P;
  std::vector<glm::dvec3>& q = this->Q;
  q.resize(n);
  z.resize(n);
  for (size_t i = 0; i < n; ++i)
  {
    z[i] = r[i] / diag[i];
  }
  p = z;
  double rz = 0, bnorm = 0;
  for (size_t i = 0; i < n; ++i)
  {
    rz += glm::dot(r[i], z[i]);
    bnorm += glm::dot(r[i], r[i]);
  }
  const double tol2 = tol * tol * bnorm;
  int done = 0;
  for (int it = 0; it < maxIt && bnorm > 0; ++it)
  {
    apply(p, q);
    double pq = 0;
    for (size_t i = 0; i < n; ++i)
    {
      pq += glm::dot(p[i], q[i]);
    }
    if (!(pq > 0) || !std::isfinite(pq))
    {
      break; // not positive definite along p: keep what was found
    }
    const double alpha = rz / pq;
    double rr = 0;
    for (size_t i = 0; i < n; ++i)
    {
      x[i] += alpha * p[i];
      r[i] -= alpha * q[i];
      rr += glm::dot(r[i], r[i]);
    }
    ++done;
    if (rr <= tol2)
    {
      break;
    }
    double rzNew = 0;
    for (size_t i = 0; i < n; ++i)
    {
      z[i] = r[i] / diag[i];
      rzNew += glm::dot(r[i], z[i]);
    }
    const double beta = rzNew / rz;
    rz = rzNew;
    for (size_t i = 0; i < n; ++i)
    {
      p[i] = z[i] + beta * p[i];
    }
  }
  return done;
}

void TetModel::SetAnchors(const std::vector<Anchor>& anchors)
{
  this->Anchors = anchors;
  for (Anchor& a : this->Anchors)
  {
    if (a.Type == Anchor::Contact)
    {
      // XPBD takes it as a one-sided constraint of compliance 1 / k = 0.
      a.Stiffness = std::numeric_limits<double>::infinity();
      a.Damping = 0;
    }
  }
  this->ContactAnchorForce.assign(this->Anchors.size(), dvec3(0.0));
}

void TetModel::SolveContactMatrix(std::vector<double>& v) const
{
  // S y = v by the Cholesky factor L (lower, row-major in ContactS), y in v;
  // a dependent row's y is 0.
  const size_t m = this->ContactRows.size();
  const std::vector<double>& L = this->ContactS;
  for (size_t i = 0; i < m; ++i)
  {
    double t = this->ContactDependent[i] ? 0.0 : v[i];
    for (size_t j = 0; j < i; ++j)
    {
      t -= L[i * m + j] * v[j];
    }
    v[i] = t / L[i * m + i];
  }
  for (size_t i = m; i-- > 0;)
  {
    double t = v[i];
    for (size_t j = i + 1; j < m; ++j)
    {
      t -= L[j * m + i] * v[j];
    }
    v[i] = this->ContactDependent[i] ? 0.0 : t / L[i * m + i];
  }
}

void TetModel::ProjectContacts(
  std::vector<glm::dvec3>& r, const std::vector<double>& diag, double h, std::vector<glm::dvec3>& z)
{
  const size_t m = this->ContactRows.size();
  std::vector<double>& u = this->ContactU;
  u.assign(m, 0.0);
  for (size_t i = 0; i < m; ++i)
  {
    const Anchor& a = this->Anchors[this->ContactRows[i]];
    for (int k = 0; k < 4; ++k)
    {
      const std::int64_t v = a.Vertex[k];
      if (v >= 0 && this->InvMass[v] > 0)
      {
        u[i] += h * a.Weight[k] * glm::dot(a.Direction, r[v]) / diag[v];
      }
    }
  }
  std::vector<double>& mu = this->ContactMu;
  mu = u;
  this->SolveContactMatrix(mu);
  // The residual update: r loses what the constraints hold (C^T mu, kept
  // in ContactMuSum), so that it stays as small as the part the CG still
  // has to remove. Left in r, that part is the contacts' whole force, many
  // orders above the tolerance, and the rounding of r.z then breaks the
  // CG's recurrence (the search directions leave the constraints).
  std::vector<double>& sum = this->ContactMuSum;
  sum.resize(m, 0.0);
  for (size_t i = 0; i < m; ++i)
  {
    sum[i] += mu[i];
    const Anchor& a = this->Anchors[this->ContactRows[i]];
    for (int k = 0; k < 4; ++k)
    {
      const std::int64_t v = a.Vertex[k];
      if (v >= 0 && this->InvMass[v] > 0)
      {
        r[v] -= (h * a.Weight[k] * mu[i]) * a.Direction;
      }
    }
  }
  z.resize(r.size());
  for (size_t v = 0; v < r.size(); ++v)
  {
    z[v] = this->InvMass[v] > 0 ? r[v] / diag[v] : dvec3(0.0);
  }
}

template<class Apply>
int TetModel::SolveConstrained(Apply&& apply, const std::vector<double>& diag,
  std::vector<glm::dvec3>& b, std::vector<glm::dvec3>& x, double h, bool first, int maxIt)
{
  const size_t n = this->X.size();
  const size_t na = this->Anchors.size();
  this->ContactAnchorForce.assign(na, dvec3(0.0));
  // The contacts that can act: a Contact anchor with a free vertex.
  std::vector<std::int32_t>& candidates = this->ContactCandidates;
  candidates.clear();
  for (size_t c = 0; c < na; ++c)
  {
    const Anchor& a = this->Anchors[c];
    bool free = false;
    for (int k = 0; k < 4; ++k)
    {
      free = free || (a.Vertex[k] >= 0 && a.Weight[k] != 0 && this->InvMass[a.Vertex[k]] > 0);
    }
    if (a.Type == Anchor::Contact && free)
    {
      candidates.push_back(static_cast<std::int32_t>(c));
    }
  }
  if (candidates.empty())
  {
    return this->ConjugateGradient(apply, diag, b, x, this->Settings.Tolerance, maxIt);
  }
  // Row c of C (in dv): h w_k n on the free vertices; C dv >= d, d = -g(base).
  auto gap = [&](const Anchor& a, const std::vector<glm::dvec3>* dv)
  {
    double g = -glm::dot(a.Direction, a.Target);
    for (int k = 0; k < 4; ++k)
    {
      const std::int64_t v = a.Vertex[k];
      if (v < 0)
      {
        continue;
      }
      dvec3 p = this->X[v];
      if (this->InvMass[v] > 0)
      {
        if (first)
        {
          p += h * this->V[v];
        }
        if (dv)
        {
          p += h * (*dv)[v];
        }
      }
      g += a.Weight[k] * glm::dot(a.Direction, p);
    }
    return g;
  };
  double bb = 0;
  for (size_t i = 0; i < n; ++i)
  {
    bb += glm::dot(b[i], b[i]);
  }
  const double tol2 = this->Settings.Tolerance * this->Settings.Tolerance * bb;
  std::vector<glm::dvec3>& r = this->ContactR;
  std::vector<glm::dvec3>& z = this->ContactG;
  std::vector<glm::dvec3>& p = this->ContactY;
  std::vector<glm::dvec3>& q = this->ContactQ;
  std::vector<glm::dvec3>& b0 = this->ContactB;
  b0 = b;
  // The active set: 1 active, 0 not yet, 2 let go. The first Newton step's
  // starts with the contacts the motion without them reaches (gap(x + h v)
  // <= 0); a later one's with the set the previous step ended with, a
  // contact let go staying free for the rest of the time step (else the
  // Newton iterates and the set can cycle: held, let go, held).
  std::vector<std::uint8_t>& state = this->ContactStepState;
  if (first || state.size() != na)
  {
    state.assign(na, 0);
  }
  std::vector<std::uint8_t>& active = this->ContactActive;
  active.resize(candidates.size());
  for (size_t i = 0; i < candidates.size(); ++i)
  {
    const std::uint8_t known = state[candidates[i]];
    active[i] = known != 0 ? known : (gap(this->Anchors[candidates[i]], nullptr) <= 0 ? 1 : 0);
  }
  int done = 0;
  for (int pass = 0; pass < 8; ++pass)
  {
    this->ContactRows.clear();
    for (size_t i = 0; i < candidates.size(); ++i)
    {
      if (active[i] == 1)
      {
        this->ContactRows.push_back(candidates[i]);
      }
    }
    const size_t m = this->ContactRows.size();
    bool changed = false;
    if (m == 0)
    {
      r = b0;
      done += this->ConjugateGradient(apply, diag, r, x, this->Settings.Tolerance, maxIt);
      for (size_t i = 0; i < n; ++i)
      {
        r[i] = -r[i]; // A x - b
      }
      for (size_t i = 0; i < candidates.size(); ++i)
      {
        if (active[i] == 0 && gap(this->Anchors[candidates[i]], &x) < 0)
        {
          active[i] = 1;
          changed = true;
        }
      }
      if (!changed)
      {
        break;
      }
      continue;
    }
    // S = C D^-1 C^T and its Cholesky factor. A contact that asks for a
    // motion the others already fix (four tool vertices on one organ
    // triangle: three vertices to move) has a pivot of rounding only: it is
    // left out of the factor (ContactDependent, multiplier 0), and what it
    // still asks is the projection's after the solve.
    std::vector<double>& S = this->ContactS;
    S.assign(m * m, 0.0);
    for (size_t i = 0; i < m; ++i)
    {
      const Anchor& ai = this->Anchors[this->ContactRows[i]];
      for (size_t j = 0; j <= i; ++j)
      {
        const Anchor& aj = this->Anchors[this->ContactRows[j]];
        double s = 0;
        for (int k = 0; k < 4; ++k)
        {
          for (int l = 0; l < 4; ++l)
          {
            const std::int64_t v = ai.Vertex[k];
            if (v >= 0 && v == aj.Vertex[l] && this->InvMass[v] > 0)
            {
              s += h * h * ai.Weight[k] * aj.Weight[l] / diag[v];
            }
          }
        }
        S[i * m + j] = s * glm::dot(ai.Direction, aj.Direction);
      }
    }
    std::vector<std::uint8_t>& dependent = this->ContactDependent;
    dependent.assign(m, 0);
    for (size_t i = 0; i < m; ++i)
    {
      const double sii = S[i * m + i];
      for (size_t j = 0; j <= i; ++j)
      {
        if (dependent[j] && j < i)
        {
          S[i * m + j] = 0;
          continue;
        }
        double t = S[i * m + j];
        for (size_t k = 0; k < j; ++k)
        {
          t -= S[i * m + k] * S[j * m + k];
        }
        if (i != j)
        {
          S[i * m + j] = t / S[j * m + j];
        }
        else if (t > 1e-9 * sii)
        {
          S[i * m + i] = std::sqrt(t);
        }
        else
        {
          dependent[i] = 1;
          for (size_t k = 0; k < i; ++k)
          {
            S[i * m + k] = 0;
          }
          S[i * m + i] = 1;
        }
      }
    }
    // A feasible start, x = D^-1 C^T S^-1 d: the smallest change in the
    // preconditioner's norm that meets every active contact. Each pass
    // starts there: started from the last pass's solution instead, a CG
    // stopped at a loose tolerance keeps the spike the correction of a
    // contact that joined puts in (measured: the energy bound broken at
    // 33 ms on the Teschner energies).
    {
      std::vector<double>& mu = this->ContactMu;
      mu.resize(m);
      for (size_t i = 0; i < m; ++i)
      {
        mu[i] = -gap(this->Anchors[this->ContactRows[i]], nullptr);
      }
      this->SolveContactMatrix(mu);
      x.assign(n, dvec3(0.0));
      for (size_t i = 0; i < m; ++i)
      {
        const Anchor& a = this->Anchors[this->ContactRows[i]];
        for (int k = 0; k < 4; ++k)
        {
          const std::int64_t v = a.Vertex[k];
          if (v >= 0 && this->InvMass[v] > 0)
          {
            x[v] += (h * a.Weight[k] * mu[i] / diag[v]) * a.Direction;
          }
        }
      }
    }
    // Projected CG on A x = b from there: r = A x - b stays a residual
    // whose projection z the search directions follow.
    apply(x, q);
    r.resize(n);
    for (size_t i = 0; i < n; ++i)
    {
      r[i] = q[i] - b0[i];
    }
    this->ContactMuSum.assign(m, 0.0);
    this->ProjectContacts(r, diag, h, z);
    p.resize(n);
    double rz = 0;
    for (size_t i = 0; i < n; ++i)
    {
      p[i] = -z[i];
      rz += glm::dot(r[i], z[i]);
    }
    for (int it = 0; it < maxIt; ++it)
    {
      double zz = 0; // |r - C^T mu|^2, the residual the constraints leave
      for (size_t i = 0; i < n; ++i)
      {
        zz += diag[i] * diag[i] * glm::dot(z[i], z[i]);
      }
      if (zz <= tol2 || !(rz > 0))
      {
        break;
      }
      apply(p, q);
      double pq = 0;
      for (size_t i = 0; i < n; ++i)
      {
        pq += glm::dot(p[i], q[i]);
      }
      if (!(pq > 0) || !std::isfinite(pq))
      {
        break;
      }
      const double alpha = rz / pq;
      for (size_t i = 0; i < n; ++i)
      {
        x[i] += alpha * p[i];
        r[i] += alpha * q[i];
      }
      ++done;
      this->ProjectContacts(r, diag, h, z);
      double rzNew = 0;
      for (size_t i = 0; i < n; ++i)
      {
        rzNew += glm::dot(r[i], z[i]);
      }
      const double beta = rzNew / rz;
      rz = rzNew;
      for (size_t i = 0; i < n; ++i)
      {
        p[i] = -z[i] + beta * p[i];
      }
    }
    // The multipliers: A x - b = C^T mu (ContactMu of the last projection).
    // A contact whose mu < 0 would pull the organ to the tool: let it go,
    // for good (what it is left violating is the projection's after the
    // solve: no cycles). One not in the set that the solve violates joins.
    this->ProjectContacts(r, diag, h, z);
    for (size_t i = 0, j = 0; i < candidates.size(); ++i)
    {
      if (active[i] == 1)
      {
        if (this->ContactMuSum[j++] < 0)
        {
          active[i] = 2;
          changed = true;
        }
      }
      else if (active[i] == 0 && gap(this->Anchors[candidates[i]], &x) < 0)
      {
        active[i] = 1; // the solve without it carries its point into the tool
        changed = true;
      }
    }
    if (!changed)
    {
      break;
    }
  }
  for (size_t i = 0; i < candidates.size(); ++i)
  {
    state[candidates[i]] = active[i];
  }
  // The force of each active contact on its material point: the impulse
  // C^T mu = h w_k mu n on vertex k over the step h, so mu n.
  for (size_t j = 0; j < this->ContactRows.size(); ++j)
  {
    const std::int32_t c = this->ContactRows[j];
    this->ContactAnchorForce[c] = std::max(0.0, this->ContactMuSum[j]) * this->Anchors[c].Direction;
  }
  for (size_t i = 0; i < n; ++i)
  {
    b[i] = -r[i];
  }
  return done;
}

void TetModel::StepImplicit(double h, const glm::dvec3* external)
{
  // Backward Euler M (v+ - v) = h (f(x + h v+) - c M v+ + f_ext), Newton on v+.
  // The first Newton step linearises at x:
  // (M (1 + h c) + h D_n + h^2 K) dv = h (f(x, v) - h K v), x += h (v + dv).
  const size_t n = this->X.size();
  this->AddForces(this->F, external, true);
  for (size_t i = 0; i < n; ++i)
  {
    this->F[i] -= this->VertexDamping(i) * this->Mass[i] * this->V[i];
  }
  // The positions stay put until the update at the end: K's geometry once.
  this->UpdateStiffnessGeometry();
  std::vector<glm::dvec3>& kv = this->Ap;
  this->MultiplyStiffness(this->V, kv);
  std::vector<glm::dvec3>& b = this->R;
  b.resize(n);
  for (size_t i = 0; i < n; ++i)
  {
    b[i] = this->InvMass[i] > 0 ? h * (this->F[i] - h * kv[i]) : dvec3(0.0);
  }
  // Diagonal (Jacobi) preconditioner: mass plus a scalar estimate of K's diagonal.
  std::vector<double>& diag = this->Diag;
  this->StiffnessDiagonal(diag);
  for (size_t i = 0; i < n; ++i)
  {
    diag[i] = this->Mass[i] * (1.0 + h * this->VertexDamping(i)) + h * h * diag[i];
  }
  auto apply = [&](const std::vector<glm::dvec3>& p, std::vector<glm::dvec3>& out)
  {
    this->MultiplyStiffness(p, out);
    for (size_t i = 0; i < n; ++i)
    {
      out[i] = this->InvMass[i] > 0
        ? this->Mass[i] * (1.0 + h * this->VertexDamping(i)) * p[i] + h * h * out[i]
        : dvec3(0.0);
    }
    for (const Anchor& a : this->Anchors)
    {
      if (a.Type != Anchor::Normal || a.Damping <= 0)
      {
        continue;
      }
      for (int k = 0; k < 4; ++k)
      {
        const std::int64_t i = a.Vertex[k];
        if (i >= 0 && this->InvMass[i] > 0)
        {
          out[i] +=
            h * a.Damping * a.Weight[k] * a.Weight[k] * glm::dot(a.Direction, p[i]) * a.Direction;
        }
      }
    }
  };
  SolveReport& rep = this->LastSolve;
  rep = SolveReport();
  rep.InitialResidual = Norm(b);
  const int maxIt = std::max(1, 5 * this->Settings.Iterations);
  std::vector<glm::dvec3>& dv = this->Dv;
  rep.LinearIterations = this->SolveConstrained(apply, diag, b, dv, h, true, maxIt);
  rep.NewtonIterations = 1;
  const int newton = std::max(1, this->Settings.NewtonIterations);
  if (newton > 1)
  {
    // Later Newton steps: the residual and the stiffness at the iterate
    // x+ = x + h (v + dv), v+ = v + dv.
    this->Xp = this->X;
    this->Vs = this->V;
    this->Acc = dv;
    const double tol = this->Settings.NewtonTolerance * rep.InitialResidual;
    // What rounding the positions leaves in the residual: (M + h^2 K) x / h
    // at 1e-12 relative, so that a body at rest (a residual of rounding
    // only, no motion to scale it) counts as converged.
    double floor = 0;
    for (size_t i = 0; i < n; ++i)
    {
      if (this->InvMass[i] > 0)
      {
        const double r = diag[i] * glm::length(this->X[i]) / h;
        floor += r * r;
      }
    }
    floor = 1e-12 * std::sqrt(floor);
    for (int k = 1;; ++k)
    {
      for (size_t i = 0; i < n; ++i)
      {
        if (this->InvMass[i] > 0)
        {
          this->V[i] = this->Vs[i] + this->Acc[i];
          this->X[i] = this->Xp[i] + h * this->V[i];
        }
      }
      this->AddForces(this->F, external, true);
      double scale = 0; // |h f| + |M v+|: below 1e-12 of it the residual is rounding
      for (size_t i = 0; i < n; ++i)
      {
        if (this->InvMass[i] > 0)
        {
          scale += h * h * glm::dot(this->F[i], this->F[i]) +
            this->Mass[i] * this->Mass[i] * glm::dot(this->V[i], this->V[i]);
        }
        b[i] = this->InvMass[i] > 0
          ? h * (this->F[i] - this->VertexDamping(i) * this->Mass[i] * this->V[i]) -
            this->Mass[i] * this->Acc[i]
          : dvec3(0.0);
      }
      // The residual of the constrained system: the last solve's contact
      // impulses C^T mu belong to it (at the solution h f - M dv + C^T mu
      // = 0). b itself stays the free residual: the solve's multipliers are
      // then the contacts' whole forces, not increments.
      std::vector<glm::dvec3>& rc = this->ContactB;
      rc = b;
      for (size_t c = 0; c < this->Anchors.size(); ++c)
      {
        const Anchor& a = this->Anchors[c];
        if (a.Type != Anchor::Contact || c >= this->ContactAnchorForce.size())
        {
          continue;
        }
        for (int k = 0; k < 4; ++k)
        {
          const std::int64_t v = a.Vertex[k];
          if (v >= 0 && this->InvMass[v] > 0)
          {
            rc[v] += (h * a.Weight[k]) * this->ContactAnchorForce[c];
          }
        }
      }
      rep.Residual = Norm(rc);
      rep.Converged =
        rep.Residual <= tol || rep.Residual <= 1e-12 * std::sqrt(scale) || rep.Residual <= floor;
      if (rep.Converged || k >= newton || !std::isfinite(rep.Residual))
      {
        break;
      }
      this->UpdateStiffnessGeometry();
      rep.LinearIterations += this->SolveConstrained(apply, diag, b, dv, h, false, maxIt);
      for (size_t i = 0; i < n; ++i)
      {
        this->Acc[i] += dv[i];
      }
      ++rep.NewtonIterations;
    }
    this->X = this->Xp;
    this->V = this->Vs;
    dv = this->Acc;
  }
  for (size_t i = 0; i < n; ++i)
  {
    if (this->InvMass[i] == 0)
    {
      this->V[i] = dvec3(0.0);
      continue;
    }
    this->V[i] += dv[i];
    this->X[i] += h * this->V[i];
  }
}

double TetModel::AnchorEnergy() const
{
  double e = 0;
  for (const Anchor& a : this->Anchors)
  {
    if (a.Type == Anchor::Contact)
    {
      continue; // holds its point, stores nothing
    }
    dvec3 p(0.0);
    for (int k = 0; k < 4; ++k)
    {
      if (a.Vertex[k] >= 0)
      {
        p += a.Weight[k] * this->X[a.Vertex[k]];
      }
    }
    if (a.Type == Anchor::ZeroLength)
    {
      e += 0.5 * a.Stiffness * glm::dot(p - a.Target, p - a.Target);
    }
    else
    {
      const double g = std::min(0.0, glm::dot(a.Direction, p - a.Target));
      e += 0.5 * a.Stiffness * g * g;
    }
  }
  return e;
}

bool TetModel::SolveStatic(const glm::dvec3* external, int maxIterations, double tolerance,
  int cgIterations, SolveReport* report)
{
  SolveReport& rep = this->LastSolve;
  rep = SolveReport();
  if (!this->Finalized)
  {
    return false;
  }
  const size_t n = this->X.size();
  std::fill(this->V.begin(), this->V.end(), dvec3(0.0));
  const auto free = [this](size_t i) { return this->InvMass[i] > 0; };
  auto residual = [&](std::vector<glm::dvec3>& r)
  {
    this->AddForces(r, external, true);
    for (size_t i = 0; i < n; ++i)
    {
      if (!free(i))
      {
        r[i] = dvec3(0.0);
      }
    }
    return Norm(r);
  };
  auto energy = [&]()
  {
    double e = this->PotentialEnergy() + this->AnchorEnergy();
    for (size_t i = 0; external && i < n; ++i)
    {
      e -= glm::dot(external[i], this->X[i] - this->X0[i]);
    }
    return e;
  };
  auto apply = [&](const std::vector<glm::dvec3>& p, std::vector<glm::dvec3>& out)
  {
    this->MultiplyStiffness(p, out);
    for (size_t i = 0; i < n; ++i)
    {
      if (!free(i))
      {
        out[i] = dvec3(0.0);
      }
    }
  };
  std::vector<glm::dvec3>& r = this->R;
  std::vector<glm::dvec3>& dx = this->Dv;
  rep.InitialResidual = rep.Residual = residual(r);
  const double tol = tolerance * rep.InitialResidual;
  while (rep.Residual > tol && rep.NewtonIterations < maxIterations && std::isfinite(rep.Residual))
  {
    this->UpdateStiffnessGeometry();
    this->StiffnessDiagonal(this->Diag);
    for (size_t i = 0; i < n; ++i)
    {
      this->Diag[i] = free(i) && this->Diag[i] > 0 ? this->Diag[i] : 1.0;
    }
    rep.LinearIterations += this->ConjugateGradient(
      apply, this->Diag, r, dx, this->Settings.Tolerance, std::max(1, cgIterations));
    // Backtracking: the full step unless it raises the energy.
    this->Xp = this->X;
    const double e0 = energy();
    double step = 1, rn = 0;
    bool accepted = false;
    for (int ls = 0; ls < 30 && !accepted; ++ls, step *= 0.5)
    {
      for (size_t i = 0; i < n; ++i)
      {
        this->X[i] = free(i) ? this->Xp[i] + step * dx[i] : this->Xp[i];
      }
      const double e1 = energy();
      rn = residual(r);
      // The energy of a small strain is a difference of O(1) invariants, so
      // near convergence it is noise: a step that lowers the residual and
      // raises the energy by less than 1e-6 of it is taken too.
      accepted = std::isfinite(rn) &&
        (e1 <= e0 + 1e-12 * std::fabs(e0) ||
          (rn < rep.Residual && e1 <= e0 + 1e-6 * std::fabs(e0)));
    }
    ++rep.NewtonIterations;
    if (!accepted)
    {
      this->X = this->Xp;
      residual(r);
      break;
    }
    rep.Residual = rn;
  }
  rep.Converged = rep.Residual <= tol;
  if (report)
  {
    *report = rep;
  }
  return rep.Converged;
}
} // namespace hss::deform
