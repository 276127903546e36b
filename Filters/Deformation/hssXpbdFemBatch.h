// Batched projection of XPBD's FEM tets (hssXpbdKernels.h): FemLanes
// neo-Hookean tets that share no vertex are projected at once, one tet per
// SIMD lane, structure of arrays.
//
// Within each group of the schedule (part 0, part 1, the serial rest), the
// first batched entries form consecutive batches of FemLanes tets with
// pairwise disjoint vertex sets (holes allowed); the rest of the group is
// swept by ProjectFemTets. Because a batch's tets touch disjoint vertices
// and multipliers, projecting them at once gives the bits of projecting them
// one after the other in the packed order: the batch order is one
// Gauss-Seidel order, whatever the machine's vector width. The kernel is
// compiled for AVX-512, AVX2 and the baseline and picked at run time.
#ifndef hssXpbdFemBatch_h
#define hssXpbdFemBatch_h

#include "hssXpbdKernels.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace hss::deform::xpbd
{
/// Tets per batch (fixed, so that the order does not depend on the machine).
constexpr std::size_t FemLanes = 8;

/// Reorders order[begin, end) (constraint indices into `ids`, 4 vertex ids
/// each) into batches: FemLanes interleaved runs of the range are taken one
/// entry each in turn, greedily, each batch skipping the entries that share
/// a vertex with it (they join a later one). Returns how many entries (a
/// multiple of FemLanes) from `begin` are batched; the rest follow in order.
std::size_t BatchFemTets(const std::vector<std::int32_t>& ids, std::vector<std::int32_t>& order,
  std::size_t begin, std::size_t end);

/// True when the entries of the batch holding packed index h, other than h,
/// share no vertex with v[0..3] (batches start at `begin`; holes skipped).
bool FitsFemBatch(const FemTet* tets, std::size_t begin, std::size_t h, const std::int32_t* v);

/// One batch's ids and rest data as structure of arrays (lane l of every
/// field is the batch's entry l): what the batched kernel reads, with aligned
/// vector loads, instead of gathering them from the entries' records.
/// TetModel keeps one per batch of its schedule beside the packed entries.
struct alignas(64) FemBatchRest
{
  double DmInv[3][3][FemLanes];
  double Volume[FemLanes];
  double Mu[FemLanes];
  double Lambda[FemLanes];
  double Alpha[FemLanes];
  /// ProjectFemTet's bounds on the step: the trust region (fem::Element::
  /// MaxStep, 0: none) and the stiff-volume stiffness k (xpbd::StiffVolume
  /// tets; 0: none).
  double MaxStep[FemLanes];
  double StiffK[FemLanes];
  std::int32_t V[4][FemLanes];
  /// 0: a hole; 1: a neo-Hookean tet (the lanes' arithmetic); 2: another law
  /// (its own entry's scalar projection).
  std::uint8_t Kind[FemLanes];
  /// 1 when a lane has a bound (MaxStep or StiffK): only such batches run
  /// the bounds' code.
  std::uint8_t Bounded;
};
/// Lane `lane` of `out` from entry t.
void PackFemLane(const FemTet& t, std::size_t lane, FemBatchRest& out);
/// The batch t[0..FemLanes).
void PackFemBatch(const FemTet* t, FemBatchRest& out);
/// True when `a` holds what PackFemBatch gives for the same entries (`b`).
bool SameFemBatch(const FemBatchRest& a, const FemBatchRest& b);

/// Projects the batches in [begin, end) (end - begin a multiple of FemLanes),
/// reading ids and rest data from rest[0 .. (end - begin) / FemLanes), the
/// packed form of those entries. Holes are skipped; a tet of another law runs
/// ProjectFemTets' scalar code on its entry.
void ProjectFemBatches(const FemTet* tets, const FemBatchRest* rest, double invH2, double* lambda,
  std::size_t begin, std::size_t end, glm::dvec3* x, const double* w);
/// The same, packing the batches first (tests and one-off sweeps).
void ProjectFemBatches(const FemTet* tets, double invH2, double* lambda, std::size_t begin,
  std::size_t end, glm::dvec3* x, const double* w);

/// The instruction sets ProjectFemBatches is compiled for (it takes the
/// widest the machine has).
enum class FemBatchIsa
{
  Baseline,
  Avx2,
  Avx512
};
/// ProjectFemBatches on a given instruction set (tests compare them); false,
/// and nothing done, when the machine lacks it.
bool ProjectFemBatchesWith(FemBatchIsa isa, const FemTet* tets, double invH2, double* lambda,
  std::size_t begin, std::size_t end, glm::dvec3* x, const double* w);
} // namespace hss::deform::xpbd

#endif
