// The batched FEM tet projection and the batching (hssXpbdFemBatch.h). The
// lane arithmetic is fem::NeoHookeanForces' and ProjectFemTet's, operation
// for operation (GLM's evaluation order), and the file is compiled without
// floating-point contraction, so every lane gives the scalar code's bits;
// the energy's log is fem::Log's kernel (hssFemLog.h) on the lanes at once.
#include "hssXpbdFemBatch.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace hss::deform::xpbd
{
using glm::dvec3;

std::size_t BatchFemTets(const std::vector<std::int32_t>& ids, std::vector<std::int32_t>& order,
  std::size_t begin, std::size_t end)
{
  if (end <= begin)
  {
    return 0;
  }
  const std::size_t n = end - begin;
  // The range as FemLanes interleaved runs (c, c + len, ...; then c + 1, ...):
  // entries of different runs lie apart in the packed (spatial) order, so
  // they rarely share a vertex, and each run keeps its own order.
  const std::size_t len = (n + FemLanes - 1) / FemLanes;
  std::vector<std::int32_t> queue;
  queue.reserve(n);
  for (std::size_t i = 0; i < len; ++i)
  {
    for (std::size_t s = 0; s < FemLanes; ++s)
    {
      if (s * len + i < n)
      {
        queue.push_back(order[begin + s * len + i]);
      }
    }
  }
  // Greedy: each batch first takes the entries that earlier ones skipped
  // (the first few of them: the skipped list stays short), then the queue.
  constexpr std::size_t Scan = 4 * FemLanes;
  std::vector<std::int32_t> out, skipped, batch;
  out.reserve(n);
  std::int32_t used[4 * FemLanes];
  std::size_t q = 0;
  for (;;)
  {
    batch.clear();
    std::size_t nUsed = 0;
    auto tryAdd = [&](std::int32_t c)
    {
      const std::int32_t* v = ids.data() + 4 * static_cast<std::size_t>(c);
      for (int k = 0; k < 4; ++k)
      {
        if (std::find(used, used + nUsed, v[k]) != used + nUsed)
        {
          return false;
        }
      }
      std::copy(v, v + 4, used + nUsed);
      nUsed += 4;
      batch.push_back(c);
      return true;
    };
    for (std::size_t i = 0; i < skipped.size() && i < Scan && batch.size() < FemLanes;)
    {
      if (tryAdd(skipped[i]))
      {
        skipped.erase(skipped.begin() + static_cast<std::ptrdiff_t>(i));
      }
      else
      {
        ++i;
      }
    }
    while (batch.size() < FemLanes && q < queue.size())
    {
      const std::int32_t c = queue[q++];
      if (!tryAdd(c))
      {
        skipped.push_back(c);
      }
    }
    if (batch.size() < FemLanes)
    {
      break;
    }
    out.insert(out.end(), batch.begin(), batch.end());
  }
  const std::size_t batched = out.size();
  // The rest (the last partial batch and what no batch took), in packed order.
  std::vector<std::int32_t> rest(batch);
  rest.insert(rest.end(), skipped.begin(), skipped.end());
  std::vector<std::size_t> at(ids.size() / 4, 0);
  for (std::size_t i = begin; i < end; ++i)
  {
    at[order[i]] = i;
  }
  std::sort(
    rest.begin(), rest.end(), [&](std::int32_t a, std::int32_t b) { return at[a] < at[b]; });
  out.insert(out.end(), rest.begin(), rest.end());
  std::copy(out.begin(), out.end(), order.begin() + begin);
  return batched;
}

bool FitsFemBatch(const FemTet* tets, std::size_t begin, std::size_t h, const std::int32_t* v)
{
  const std::size_t b = begin + (h - begin) / FemLanes * FemLanes;
  for (std::size_t j = b; j < b + FemLanes; ++j)
  {
    if (j == h || tets[j].V[0] < 0)
    {
      continue;
    }
    for (int k = 0; k < 4; ++k)
    {
      for (int m = 0; m < 4; ++m)
      {
        if (tets[j].V[k] == v[m])
        {
          return false;
        }
      }
    }
  }
  return true;
}

void PackFemLane(const FemTet& t, std::size_t l, FemBatchRest& out)
{
  const bool hole = t.V[0] < 0;
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      out.DmInv[i][j][l] = hole ? 0.0 : t.E.DmInv[i][j];
    }
  }
  out.Volume[l] = hole ? 0.0 : t.E.Volume;
  out.Mu[l] = hole ? 0.0 : t.E.Mu;
  out.Lambda[l] = hole ? 0.0 : t.E.Lambda;
  out.Alpha[l] = hole ? 0.0 : t.Alpha;
  out.MaxStep[l] = hole ? 0.0 : static_cast<double>(t.E.MaxStep);
  out.StiffK[l] = hole ? 0.0 : StiffVolumeStiffness(t.E);
  for (int k = 0; k < 4; ++k)
  {
    out.V[k][l] = hole ? 0 : t.V[k];
  }
  out.Kind[l] = hole ? 0 : (t.E.Model == MaterialModel::NeoHookean ? 1 : 2);
  out.Bounded = 0;
  for (std::size_t k = 0; k < FemLanes; ++k)
  {
    out.Bounded |= out.MaxStep[k] > 0 || out.StiffK[k] > 0 ? 1 : 0;
  }
}

void PackFemBatch(const FemTet* t, FemBatchRest& out)
{
  for (std::size_t l = 0; l < FemLanes; ++l)
  {
    PackFemLane(t[l], l, out);
  }
}

bool SameFemBatch(const FemBatchRest& a, const FemBatchRest& b)
{
  return std::memcmp(a.DmInv, b.DmInv, sizeof(a.DmInv)) == 0 &&
    std::memcmp(a.Volume, b.Volume, sizeof(a.Volume)) == 0 &&
    std::memcmp(a.Mu, b.Mu, sizeof(a.Mu)) == 0 &&
    std::memcmp(a.Lambda, b.Lambda, sizeof(a.Lambda)) == 0 &&
    std::memcmp(a.Alpha, b.Alpha, sizeof(a.Alpha)) == 0 &&
    std::memcmp(a.MaxStep, b.MaxStep, sizeof(a.MaxStep)) == 0 &&
    std::memcmp(a.StiffK, b.StiffK, sizeof(a.StiffK)) == 0 &&
    std::memcmp(a.V, b.V, sizeof(a.V)) == 0 && std::memcmp(a.Kind, b.Kind, sizeof(a.Kind)) == 0 &&
    a.Bounded == b.Bounded;
}

namespace
{
typedef double Lanes __attribute__((vector_size(FemLanes * sizeof(double))));
typedef std::int64_t IntLanes __attribute__((vector_size(FemLanes * sizeof(std::int64_t))));

// glm::dot's order; a macro, since a function returning Lanes outside the
// AVX-512 clone would change the ABI.
#define HSS_DOT(a, b) ((a)[0] * (b)[0] + (a)[1] * (b)[1] + (a)[2] * (b)[2])

/// One batch: entries t[0..FemLanes), their packed form r; the lanes that
/// are neo-Hookean tets at once.
__attribute__((always_inline)) inline void ProjectBatch(
  const FemTet* t, const FemBatchRest& r, double invH2, double* lambda, dvec3* x, const double* w)
{
  bool on[FemLanes];
  for (std::size_t l = 0; l < FemLanes; ++l)
  {
    on[l] = r.Kind[l] == 1;
    if (r.Kind[l] == 2)
    {
      ProjectFemTet(t[l], invH2, lambda[l], x, w); // its vertices are its own
    }
  }
  // Rest data: aligned loads of the packed batch (holes: 0); positions and
  // inverse masses gathered per lane (off lanes: 0).
  Lanes p[4][3], wv[4], dm[3][3], vol, mu, lam, alpha, lambdaC;
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      std::memcpy(&dm[i][j], r.DmInv[i][j], sizeof(Lanes));
    }
  }
  std::memcpy(&vol, r.Volume, sizeof(Lanes));
  std::memcpy(&mu, r.Mu, sizeof(Lanes));
  std::memcpy(&lam, r.Lambda, sizeof(Lanes));
  std::memcpy(&alpha, r.Alpha, sizeof(Lanes));
  std::memcpy(&lambdaC, lambda, sizeof(Lanes));
  for (std::size_t l = 0; l < FemLanes; ++l)
  {
    for (int k = 0; k < 4; ++k)
    {
      const dvec3 q = on[l] ? x[r.V[k][l]] : dvec3(0.0);
      p[k][0][l] = q.x;
      p[k][1][l] = q.y;
      p[k][2][l] = q.z;
      wv[k][l] = on[l] ? w[r.V[k][l]] : 0.0;
    }
  }
  // fem::NeoHookeanForces: F = Ds DmInv (column j: sum over k of Ds_k DmInv[j][k]).
  Lanes ds[3][3];
  for (int j = 0; j < 3; ++j)
  {
    for (int d = 0; d < 3; ++d)
    {
      ds[j][d] = p[j + 1][d] - p[0][d];
    }
  }
  Lanes F[3][3];
  for (int j = 0; j < 3; ++j)
  {
    for (int i = 0; i < 3; ++i)
    {
      F[j][i] = ds[0][i] * dm[j][0] + ds[1][i] * dm[j][1] + ds[2][i] * dm[j][2];
    }
  }
  const Lanes ic = HSS_DOT(F[0], F[0]) + HSS_DOT(F[1], F[1]) + HSS_DOT(F[2], F[2]);
  const Lanes J = F[0][0] * (F[1][1] * F[2][2] - F[2][1] * F[1][2]) -
    F[1][0] * (F[0][1] * F[2][2] - F[2][1] * F[0][2]) +
    F[2][0] * (F[0][1] * F[1][2] - F[1][1] * F[0][2]);
  Lanes cof[3][3];
  for (int j = 0; j < 3; ++j)
  {
    const Lanes* a = F[(j + 1) % 3];
    const Lanes* b = F[(j + 2) % 3];
    cof[j][0] = a[1] * b[2] - b[1] * a[2];
    cof[j][1] = a[2] * b[0] - b[2] * a[0];
    cof[j][2] = a[0] * b[1] - b[0] * a[1];
  }
  const Lanes sF = mu * (1 - 1 / (ic + 1));
  const Lanes sCof = lam * (J - alpha);
  const Lanes negVol = -vol;
  Lanes A[3][3];
  for (int j = 0; j < 3; ++j)
  {
    for (int i = 0; i < 3; ++i)
    {
      A[j][i] = (F[j][i] * sF + cof[j][i] * sCof) * negVol;
    }
  }
  // H = A DmInv^T; f1..f3 its columns, f0 minus their sum.
  Lanes f[4][3];
  for (int j = 0; j < 3; ++j)
  {
    for (int i = 0; i < 3; ++i)
    {
      f[j + 1][i] = A[0][i] * dm[0][j] + A[1][i] * dm[1][j] + A[2][i] * dm[2][j];
    }
  }
  for (int i = 0; i < 3; ++i)
  {
    f[0][i] = -(f[1][i] + f[2][i] + f[3][i]);
  }
  // fem::Log lane by lane: its kernel on all lanes at once, std::log where
  // the kernel does not apply; off lanes 0.
  const Lanes logArg = (ic + 1) / 4;
  Lanes logs = fem::LogOfNormal<Lanes, IntLanes>(logArg);
  for (std::size_t l = 0; l < FemLanes; ++l)
  {
    if (!on[l])
    {
      logs[l] = 0.0;
    }
    else if (!fem::LogIsNormal(logArg[l]))
    {
      logs[l] = std::log(logArg[l]);
    }
  }
  const Lanes jm = J - alpha, om = 1 - alpha;
  const Lanes energy =
    vol * (0.5 * mu * (ic - 3) + 0.5 * lam * (jm * jm - om * om) - 0.5 * mu * logs);
  // ProjectFemTet: C = sqrt(2 V Psi), compliance 1.
  Lanes C;
  for (std::size_t l = 0; l < FemLanes; ++l)
  {
    C[l] = __builtin_sqrt(2 * energy[l]);
  }
  Lanes f2[4];
  for (int k = 0; k < 4; ++k)
  {
    f2[k] = HSS_DOT(f[k], f[k]);
  }
  const Lanes denom = (wv[0] * f2[0] + wv[1] * f2[1] + wv[2] * f2[2] + wv[3] * f2[3]) / (C * C);
  Lanes dl = (-C - invH2 * lambdaC) / (denom + invH2);
  Lanes s = dl / C;
  for (std::size_t l = 0; r.Bounded && l < FemLanes; ++l)
  {
    if (!on[l])
    {
      continue;
    }
    // ProjectFemTet's bound on s = dl / C (HUGE_VAL on an unbounded lane).
    const double wl[4] = { wv[0][l], wv[1][l], wv[2][l], wv[3][l] };
    const double fl[4] = { f2[0][l], f2[1][l], f2[2][l], f2[3][l] };
    const double sMax = StepBound(r.MaxStep[l], r.StiffK[l], wl, fl);
    if (std::fabs(dl[l] / C[l]) > sMax)
    {
      dl[l] = std::copysign(sMax * C[l], dl[l]);
      s[l] = dl[l] / C[l];
    }
  }
  // The new positions on all lanes at once (a batch's tets share no
  // vertex, so each lane's gathered position is the one it updates: the
  // same operations as updating it in place), stored on the lanes that
  // take the step.
  Lanes q[4][3];
  for (int k = 0; k < 4; ++k)
  {
    const Lanes ws = wv[k] * s;
    for (int d = 0; d < 3; ++d)
    {
      q[k][d] = p[k][d] - ws * f[k][d];
    }
  }
  for (std::size_t l = 0; l < FemLanes; ++l)
  {
    if (!on[l] || !(energy[l] > 1e-300) || !std::isfinite(dl[l]))
    {
      continue;
    }
    lambda[l] += dl[l];
    for (int k = 0; k < 4; ++k)
    {
      x[r.V[k][l]] = dvec3(q[k][0][l], q[k][1][l], q[k][2][l]);
    }
  }
}

using Kernel = void (*)(const FemTet*, const FemBatchRest*, double, double*, std::size_t,
  std::size_t, dvec3*, const double*);

#define HSS_FEM_BATCHES(name, attributes)                                                          \
  attributes void name(const FemTet* tets, const FemBatchRest* rest, double invH2, double* lambda, \
    std::size_t begin, std::size_t end, dvec3* x, const double* w)                                 \
  {                                                                                                \
    for (std::size_t c = begin, b = 0; c + FemLanes <= end; c += FemLanes, ++b)                    \
    {                                                                                              \
      for (std::size_t o = 0; o < sizeof(FemBatchRest); o += 64)                                   \
        __builtin_prefetch(reinterpret_cast<const char*>(rest + b + 2) + o);                       \
      ProjectBatch(tets + c, rest[b], invH2, lambda + c, x, w);                                    \
    }                                                                                              \
  }
HSS_FEM_BATCHES(BatchesAvx512, __attribute__((target("avx512f,avx512dq,avx512vl"))))
HSS_FEM_BATCHES(BatchesAvx2, __attribute__((target("avx2"))))
HSS_FEM_BATCHES(BatchesBaseline, )
#undef HSS_FEM_BATCHES

#undef HSS_DOT

bool Supports(FemBatchIsa isa)
{
  __builtin_cpu_init();
  switch (isa)
  {
    case FemBatchIsa::Avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
        __builtin_cpu_supports("avx512vl");
    case FemBatchIsa::Avx2:
      return __builtin_cpu_supports("avx2");
    default:
      return true;
  }
}

Kernel KernelOf(FemBatchIsa isa)
{
  return isa == FemBatchIsa::Avx512 ? BatchesAvx512
                                    : (isa == FemBatchIsa::Avx2 ? BatchesAvx2 : BatchesBaseline);
}

Kernel PickKernel()
{
  for (FemBatchIsa isa : { FemBatchIsa::Avx512, FemBatchIsa::Avx2 })
  {
    if (Supports(isa))
    {
      return KernelOf(isa);
    }
  }
  return BatchesBaseline;
}

std::vector<FemBatchRest> Packed(const FemTet* tets, std::size_t begin, std::size_t end)
{
  std::vector<FemBatchRest> rest(end > begin ? (end - begin) / FemLanes : 0);
  for (std::size_t b = 0; b < rest.size(); ++b)
  {
    PackFemBatch(tets + begin + b * FemLanes, rest[b]);
  }
  return rest;
}
} // namespace

void ProjectFemBatches(const FemTet* tets, const FemBatchRest* rest, double invH2, double* lambda,
  std::size_t begin, std::size_t end, dvec3* x, const double* w)
{
  static const Kernel kernel = PickKernel();
  kernel(tets, rest, invH2, lambda, begin, end, x, w);
}

void ProjectFemBatches(const FemTet* tets, double invH2, double* lambda, std::size_t begin,
  std::size_t end, dvec3* x, const double* w)
{
  const std::vector<FemBatchRest> rest = Packed(tets, begin, end);
  ProjectFemBatches(tets, rest.data(), invH2, lambda, begin, end, x, w);
}

bool ProjectFemBatchesWith(FemBatchIsa isa, const FemTet* tets, double invH2, double* lambda,
  std::size_t begin, std::size_t end, dvec3* x, const double* w)
{
  if (!Supports(isa))
  {
    return false;
  }
  const std::vector<FemBatchRest> rest = Packed(tets, begin, end);
  KernelOf(isa)(tets, rest.data(), invH2, lambda, begin, end, x, w);
  return true;
}
} // namespace hss::deform::xpbd
